"""Writing libFAUDES ``.gen`` files (a ``System``: controllable events carry ``+C+``).

States are numbered from 1 (libFAUDES' first index); events are named
``e<label>``, or ``<name>_<label>`` when the event has a name, so that
distinct events never share a symbol; :func:`event_from_gen_name` reads
such a name back (the reader is :mod:`.gen_reader`).
"""

from __future__ import annotations

import re
from pathlib import Path

from ..automata import Automaton, Event

_SYMBOL = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


_SUFFIXED = re.compile(r"^(?P<name>.+)_(?P<label>0|[1-9][0-9]*)$")
_NUMBERED = re.compile(r"^e(?P<label>0|[1-9][0-9]*)$")


def gen_event_name(ev: Event) -> str:
    """The libFAUDES symbol of an event."""
    if ev.name and _SYMBOL.match(ev.name):
        return f"{ev.name}_{ev.label}"
    return f"e{ev.label}"


def event_from_gen_name(symbol: str) -> tuple[int, str | None] | None:
    """``(label, name)`` of a symbol :func:`gen_event_name` could have
    written (``start1_11``, ``e11``), else None.

    >>> event_from_gen_name("start1_11"), event_from_gen_name("e11"), event_from_gen_name("alpha")
    ((11, 'start1'), (11, None), None)
    """
    m = _NUMBERED.match(symbol)
    if m:
        return int(m.group("label")), None
    m = _SUFFIXED.match(symbol)
    if m:
        return int(m.group("label")), m.group("name")
    return None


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
