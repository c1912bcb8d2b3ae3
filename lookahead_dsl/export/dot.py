"""Deterministic Graphviz DOT for an automaton: the one writer, for ``build``
files, ``tct dot`` and the pictures of ``render``.

States in number order, edges sorted by (source, label, target); an arrow
from an invisible point into the initial state; marker states are double
circles; controllable events solid, uncontrollable dashed; each state shows
its number and, when it has one, its label.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Hashable

from ..automata import Automaton


def dot_quote(text: object) -> str:
    """``text`` as a DOT double-quoted string (backslashes, quotes and
    newlines escaped)."""
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def state_text(label: Hashable, nested: bool = False) -> str:
    """A state label as shown: a product state ``(7, 4, 1)`` as ``7,4,1``,
    inner tuples in parentheses: ``(0,0),(1,0)``."""
    if isinstance(label, tuple):
        inner = ",".join(state_text(x, True) for x in label)
        return f"({inner})" if nested else inner
    return str(label)


def dot_text(g: Automaton, name: str | None = None, event_text: Callable[[int], str] | None = None) -> str:
    """The DOT text of ``g`` (files and pictures alike); ``event_text`` shows an
    event label differently (robot pictures: N/E/S/W)."""
    title = name or g.name or "G"
    lines = [f"digraph {dot_quote(title)} {{", "  rankdir=LR;", '  node [shape=circle, fontname="Helvetica"];',
             '  edge [fontname="Helvetica"];']
    if g.initial is not None:
        lines += ['  __start [shape=point, label=""];', f"  __start -> {g.initial};"]
    for s in range(g.num_states):
        text = str(s)
        if g.state_labels is not None and state_text(g.label_of(s)) != text:
            text += "\n" + state_text(g.label_of(s))
        shape = ", shape=doublecircle" if s in g.marked else ""
        lines.append(f"  {s} [label={dot_quote(text)}{shape}];")
    for src, label, dst in g.transitions():
        ev = g.events.get(label)
        style = "" if ev is None or ev.controllable else ", style=dashed"
        lines.append(f"  {src} -> {dst} [label={dot_quote(event_text(label) if event_text else _event(g, label))}"
                     f"{style}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _event(g: Automaton, label: int) -> str:
    """``name (label)`` for a named event, else the label."""
    ev = g.events.get(label)
    return f"{ev.name} ({label})" if ev is not None and ev.name else str(label)


def write_dot(g: Automaton, path: str | Path, name: str | None = None) -> Path:
    """Write :func:`dot_text` to ``path``."""
    path = Path(path)
    path.write_text(dot_text(g, name), encoding="utf-8")
    return path
