"""TCT control data as text (``condat``'s output, ``supreduce``'s input).

The text names the supervisor, says whether it is controllable and lists,
after ``control data:``, each supervisor state where events are disabled
(``6:   11   13``; several entries may share a line, as TCT's ``printdat``
writes them, and ``empty.`` means none).

>>> text = condat_text("SUPDAT", "SUPER", "FACT", {3: [11], 6: [11, 13]}, True)
>>> parse_condat(text)
{3: [11], 6: [11, 13]}
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping, Sequence

from ..diagnostics import Diagnostic, DiagnosticError, Span
from .reading import read_text

_ENTRY = re.compile(r"(?P<state>[0-9]+):|(?P<event>[0-9]+)|(?P<empty>empty\.)|(?P<other>\S+)")


def condat_text(name: str, sup: str, plant: str, data: Mapping[int, Sequence[int]], controllable: bool) -> str:
    """The control data of ``sup`` w.r.t. ``plant`` as TCT prints it."""
    lines = [
        f"{name}    # condat of {sup} w.r.t. {plant}",
        "",
        "Control data are displayed as a list of supervisor states",
        "where disabling occurs, together with the events that must",
        "be disabled there.",
        "",
        f"{sup} is {'CONTROLLABLE' if controllable else 'NOT CONTROLLABLE'}",
        "",
        "control data:",
        "",
    ]
    lines += [f"{state}:   " + "   ".join(str(e) for e in events) for state, events in data.items()]
    return "\n".join(lines) + "\n"


def read_condat(path: str | Path) -> dict[int, list[int]]:
    """Read a control data file (E901 when unreadable, E931 when malformed)."""
    return parse_condat(read_text(path, hint="give the file `lookahead tct condat` wrote"), str(path))


def parse_condat(text: str, filename: str = "<condat>") -> dict[int, list[int]]:
    """``{state: sorted disabled events}`` from control data text."""
    head, found, body = text.partition("control data:")
    if not found:
        last = head.count("\n") + 1
        raise DiagnosticError(Diagnostic("E931", "no `control data:` line", Span(filename, last, 1), _HINT))
    first_line = head.count("\n") + 1
    data: dict[int, set[int]] = {}
    state = None
    for number, line in enumerate(body.split("\n"), first_line):
        for m in _ENTRY.finditer(line.split("#", 1)[0]):
            if m.group("state"):
                state = int(m.group("state"))
                data.setdefault(state, set())
            elif m.group("event") and state is not None:
                data[state].add(int(m.group("event")))
            elif not m.group("empty"):
                col = (
                    m.start()
                    + 1
                    + (len("control data:") + len(head.rsplit("\n", 1)[-1]) if number == first_line else 0)
                )
                raise DiagnosticError(
                    Diagnostic(
                        "E931",
                        f"expected `STATE:` or an event number, found `{_shown(m.group())}`",
                        Span(filename, number, col, number, col + len(m.group())),
                        _HINT,
                    )
                )
    return {s: sorted(e) for s, e in sorted(data.items())}


_HINT = "control data list `STATE:   EVENT EVENT ...` after `control data:`, as `lookahead tct condat` writes it"


def _shown(text: str, width: int = 30) -> str:
    text = "".join(c if c.isprintable() else "?" for c in text)
    return text if len(text) <= width else text[: width - 3] + "..."
