"""Pictures through Graphviz: any automaton, and the warehouse grid.

``render_automaton`` lays an automaton out with ``dot``; robot models show
their cells as state labels and moves as N/E/S/W.  ``render_grid`` draws the
warehouse (see :mod:`.grid`) with ``neato -n2`` at pinned positions.  Both
return the picture's bytes in ``fmt`` ("svg", "png", "pdf", ...).
"""

from __future__ import annotations

from typing import Callable, Hashable, Sequence

import graphviz

from ..automata.automaton import Automaton
from ..semantics.model import Model
from ..warehouse.robots import RobotModel
from .dot import state_text
from .grid import grid_dot

FORMATS = ("svg", "png", "pdf")
_ARROW = {"north": "N", "east": "E", "south": "S", "west": "W"}


class RenderError(Exception):
    """Graphviz is missing or failed."""


def _pipe(source: str, fmt: str, engine: str, neato_no_op: int | None = None) -> bytes:
    if fmt not in FORMATS:
        raise RenderError(f"unknown picture format {fmt!r} (use {', '.join(FORMATS)})")
    try:
        return graphviz.Source(source).pipe(format=fmt, engine=engine, neato_no_op=neato_no_op)
    except graphviz.ExecutableNotFound as exc:
        raise RenderError("Graphviz is not installed (`dot` not found)") from exc
    except graphviz.CalledProcessError as exc:
        raise RenderError(f"Graphviz failed: {exc.stderr.decode(errors='replace').strip()}") from exc


def _quote(text: object) -> str:
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"') + '"'


def automaton_dot(
    g: Automaton,
    state_label: Callable[[int], Hashable] | None = None,
    event_label: Callable[[int], str] | None = None,
) -> str:
    """DOT text for a picture of ``g``: states by number, sorted edges, an
    arrow into the initial state, marker states with a double ring, controllable
    events solid and uncontrollable dashed; parallel events share an edge.
    Product states show as ``7,4,1`` (inner tuples in parentheses)."""
    name_of = state_label or g.label_of
    event_of = event_label or (lambda label: str(g.events[label]) if label in g.events else str(label))
    lines = [
        f"digraph {_quote(g.name or 'G')} {{",
        '  graph [rankdir="LR", fontname="Helvetica"];',
        '  node [shape="circle", fontname="Helvetica"];',
        '  edge [fontname="Helvetica", fontsize="11"];',
    ]
    if g.initial is not None:
        lines.append('  init [shape="point", width="0.08", label=""];')
        lines.append(f"  init -> s{g.initial};")
    for s in range(g.num_states):
        text = state_text(name_of(s))
        shape = "circle" if len(text) <= 4 else "ellipse"
        rings = ", peripheries=2" if s in g.marked else ""
        lines.append(f"  s{s} [label={_quote(text)}, shape={shape}{rings}];")
    grouped: dict[tuple[int, int, bool], list[int]] = {}
    for src, label, dst in g.transitions():
        ctrl = g.events[label].controllable if label in g.events else True
        grouped.setdefault((src, dst, ctrl), []).append(label)
    for (src, dst, ctrl), labels in sorted(grouped.items()):
        style = "solid" if ctrl else "dashed"
        text = ",".join(event_of(l) for l in labels)
        lines.append(f"  s{src} -> s{dst} [label={_quote(text)}, style={style}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def robot_dot(rm: RobotModel) -> str:
    """DOT text of a robot model: cells as state labels, N/E/S/W moves."""
    g = rm.automaton
    return automaton_dot(
        g,
        state_label=lambda s: g.label_of(s),
        event_label=lambda label: _ARROW.get(rm.direction.get(label, ""), str(label)),
    )


def render_automaton(g: Automaton | RobotModel, fmt: str = "svg") -> bytes:
    """A picture of an automaton (or a robot model) in ``fmt``."""
    source = robot_dot(g) if isinstance(g, RobotModel) else automaton_dot(g)
    return _pipe(source, fmt, "dot")


def render_grid(model: Model, robots: Sequence[RobotModel], fmt: str = "svg") -> bytes:
    """A picture of the warehouse with the robots' tasks and path regions."""
    return _pipe(grid_dot(model, robots), fmt, "neato", neato_no_op=2)
