"""JSON export of automata (the state maps beside ADS files are formats/ads.py's).

An automaton as JSON (keys in this order, lists sorted)::

    {"name": "ROBOT1", "states": 34, "initial": 0, "marked": [33],
     "events": [{"label": 11, "controllable": true, "name": "north1"}, ...],
     "transitions": [[0, 15, 1], ...], "state_labels": [0, 7, ...]}

``state_labels`` is present when the automaton has labels; tuples become
lists.  :func:`automaton_from_json` reads it back (round trip).
"""

from __future__ import annotations

import json
from typing import Any

from ..automata.automaton import Automaton, Event
from ..formats.labels import label_from_json, label_json


def automaton_data(g: Automaton) -> dict[str, Any]:
    """The automaton as a JSON-ready dict (see the module docstring)."""
    data: dict[str, Any] = {
        "name": g.name,
        "states": g.num_states,
        "initial": g.initial,
        "marked": sorted(g.marked),
        "events": [
            {"label": e.label, "controllable": e.controllable, "name": e.name} for _, e in sorted(g.events.items())
        ],
        "transitions": [list(t) for t in g.transitions()],
    }
    if g.state_labels is not None:
        data["state_labels"] = [label_json(x) for x in g.state_labels]
    return data


def dumps(data: Any) -> str:
    """Deterministic JSON text: one top-level key a line, and one item a line
    for lists of lists or objects (the files stay short and diffable)."""
    if not isinstance(data, dict):
        return json.dumps(data) + "\n"
    parts = []
    for key, value in data.items():
        head = f"  {json.dumps(key)}: "
        if isinstance(value, list) and value and isinstance(value[0], (list, dict)):
            items = ",\n".join(f"    {json.dumps(v)}" for v in value)
            parts.append(f"{head}[\n{items}\n  ]")
        else:
            parts.append(head + json.dumps(value))
    return "{\n" + ",\n".join(parts) + "\n}\n" if parts else "{}\n"


def automaton_json(g: Automaton) -> str:
    """The automaton as JSON text."""
    return dumps(automaton_data(g))


def automaton_from_json(text: str) -> Automaton:
    """Read :func:`automaton_json` output back."""
    data = json.loads(text)
    events = [Event(e["label"], e["controllable"], e.get("name")) for e in data["events"]]
    labels = data.get("state_labels")
    return Automaton.build(
        data["name"],
        events,
        data["states"],
        [tuple(t) for t in data["transitions"]],
        initial=data["initial"] if data["initial"] is not None else 0,
        marked=data["marked"],
        state_labels=[label_from_json(x) for x in labels] if labels is not None else None,
    )
