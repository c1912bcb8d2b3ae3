"""Deterministic Graphviz DOT for an automaton: the one writer, for ``build``
files, ``tct dot`` and the pictures of ``render``.

States in number order, edges sorted by (source, label, target); an arrow
from an invisible point into the initial state; marker states are double
circles; controllable events solid, uncontrollable dashed; each state shows
its number and, when it has one, its label; each event its name and label.
Pictures may show only numbers (to read beside TCT's ``condat``: "disable at
6: 11") or only names (:data:`LABELS`), and lay out top to bottom.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Hashable

from ..automata import Automaton

# What states and events show: their numbers, their names, or both.
LABELS = ("number", "name", "both")
# Graphviz's rankdir for each layout.
RANKDIR = {"left-right": "LR", "top-bottom": "TB"}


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


def dot_text(
    g: Automaton,
    name: str | None = None,
    event_name: Callable[[int], str | None] | None = None,
    *,
    states: str = "both",
    events: str = "both",
    layout: str = "left-right",
) -> str:
    """The DOT text of ``g`` (files and pictures alike).

    ``states`` and ``events`` say what each shows (one of :data:`LABELS`);
    ``event_name`` names an event label differently (robot pictures: N/E/S/W);
    ``layout`` is a key of :data:`RANKDIR`.
    """
    title = name or g.name or "G"
    lines = [
        f"digraph {dot_quote(title)} {{",
        f"  rankdir={RANKDIR[layout]};",
        '  node [shape=circle, fontname="Helvetica"];',
        '  edge [fontname="Helvetica"];',
    ]
    if g.initial is not None:
        lines += ['  __start [shape=point, label=""];', f"  __start -> {g.initial};"]
    for s in range(g.num_states):
        shape = ", shape=doublecircle" if s in g.marked else ""
        lines.append(f"  {s} [label={dot_quote(_state(g, s, states))}{shape}];")
    named = event_name or (lambda label: _name(g, label))
    for src, label, dst in g.transitions():
        ev = g.events.get(label)
        style = "" if ev is None or ev.controllable else ", style=dashed"
        lines.append(f"  {src} -> {dst} [label={dot_quote(_shown(label, named(label), events))}{style}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _state(g: Automaton, s: int, shown: str) -> str:
    """What state ``s`` shows: its number, its label, or both (the label
    below the number, left out where it is the number)."""
    label = state_text(g.label_of(s)) if g.state_labels is not None else None
    if shown == "number" or label is None:
        return str(s)
    if shown == "name":
        return label
    return str(s) if label == str(s) else f"{s}\n{label}"


def _name(g: Automaton, label: int) -> str | None:
    ev = g.events.get(label)
    return ev.name if ev is not None else None


def _shown(label: int, name: str | None, shown: str) -> str:
    """An event as shown: its label, its name, or ``name (label)`` (an
    unnamed event shows its label)."""
    if name is None or shown == "number":
        return str(label)
    return name if shown == "name" else f"{name} ({label})"


def write_dot(g: Automaton, path: str | Path, name: str | None = None) -> Path:
    """Write :func:`dot_text` to ``path``."""
    path = Path(path)
    path.write_text(dot_text(g, name), encoding="utf-8")
    return path
