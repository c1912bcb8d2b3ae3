"""libFAUDES ``.gen`` files (a ``System``: controllable events carry ``+C+``).

States are numbered from 1 (libFAUDES' first index); events are named
``e<label>``, or ``<name>_<label>`` when the event has a name, so that
distinct events never share a symbol.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..automata import Automaton, Event

_SYMBOL = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def gen_event_name(ev: Event) -> str:
    """The libFAUDES symbol of an event."""
    if ev.name and _SYMBOL.match(ev.name):
        return f"{ev.name}_{ev.label}"
    return f"e{ev.label}"


def gen_text(g: Automaton, name: str | None = None) -> str:
    """The ``.gen`` text of ``g``."""
    title = (name or g.name or "G").replace('"', "'")
    names = {label: gen_event_name(ev) for label, ev in g.events.items()}
    lines = [f'<Generator name="{title}" ftype="System">', "", "<Alphabet>"]
    for label in sorted(g.events):
        lines.append(names[label] + (" +C+" if g.events[label].controllable else ""))
    lines += ["</Alphabet>", "", "<States>"]
    lines += [str(s + 1) for s in range(g.num_states)]
    lines += ["</States>", "", "<TransRel>"]
    lines += [f"{src + 1} {names[label]} {dst + 1}" for src, label, dst in g.transitions()]
    lines += ["</TransRel>", "", "<InitStates>"]
    lines += [] if g.initial is None else [str(g.initial + 1)]
    lines += ["</InitStates>", "", "<MarkedStates>"]
    lines += [str(m + 1) for m in sorted(g.marked)]
    lines += ["</MarkedStates>", "", "</Generator>"]
    return "\n".join(lines) + "\n"


def write_gen(g: Automaton, path: str | Path, name: str | None = None) -> Path:
    """Write :func:`gen_text` to ``path``."""
    path = Path(path)
    path.write_text(gen_text(g, name), encoding="utf-8")
    return path
