"""State labels as JSON data and back (the state maps beside ADS files,
the JSON export).

>>> label_json((3, (1, "a"))), label_from_json([3, [1, "a"]])
([3, [1, 'a']], (3, (1, 'a')))
"""

from __future__ import annotations

from typing import Any, Hashable


def label_json(label: Hashable) -> Any:
    """A state label as JSON data: tuples become lists, recursively; a label
    of another type becomes its text."""
    if isinstance(label, (tuple, list)):
        return [label_json(x) for x in label]
    if isinstance(label, (int, str, float, bool)) or label is None:
        return label
    return str(label)


def label_from_json(data: Any) -> Hashable:
    """A state label read back from JSON data: lists become tuples, recursively."""
    if isinstance(data, list):
        return tuple(label_from_json(x) for x in data)
    return data
