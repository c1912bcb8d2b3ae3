"""Pictures in Jupyter: automata, compiled warehouses and runs show themselves.

IPython shows an object through its ``_repr_svg_`` / ``_repr_html_`` methods
when it has them.  :func:`install` (called by :mod:`lookahead_dsl.api`, so
the stages below this one stay free of pictures) gives them to

- :class:`~lookahead_dsl.automata.Automaton` and
  :class:`~lookahead_dsl.warehouse.robots.RobotModel`: the ``render``
  picture (Graphviz ``dot``), up to :data:`MAX_STATES` states;
- :class:`~lookahead_dsl.warehouse.plant.Compiled`: the warehouse grid with
  the robots' tasks (``render --grid``, Graphviz ``neato``);
- :class:`~lookahead_dsl.online.Run`: the replay, as the animated SVG and
  as the page with play/pause and the step list (in an ``<iframe>``, so its
  style and keys stay inside it).

A method returns None when there is nothing it can draw (Graphviz missing
or failing, too many states or cells, a run without its spec); IPython then
shows the object's text ``repr``.  Nothing here raises.
"""

from __future__ import annotations

import html
import re
from typing import Any

from ..automata import Automaton
from ..diagnostics import DiagnosticError
from ..online import Run
from ..warehouse.plant import Compiled
from ..warehouse.robots import RobotModel, robot_models
from .render import RenderError, render_automaton, render_grid
from .replay_render import render_replay

# dot needs seconds for a few hundred states, and a bigger picture shows nothing.
MAX_STATES = 200
# A warehouse drawn cell by cell (grid and replay) up to this many cells.
MAX_CELLS = 2500
# The replay page's panel (controls, current step, step list) beside the picture.
PANEL_WIDTH = 480
PANEL_HEIGHT = 620


def automaton_svg(g: Automaton | RobotModel) -> str | None:
    """The picture of an automaton or a robot model, or None."""
    states = g.automaton.num_states if isinstance(g, RobotModel) else g.num_states
    if states > MAX_STATES:
        return None
    try:
        return render_automaton(g, "svg").decode("utf-8")
    except RenderError:
        return None


def compiled_svg(compiled: Compiled) -> str | None:
    """The warehouse of a compiled spec with its robots' tasks, or None."""
    model = compiled.model
    if model is None or not _drawable(model):
        return None
    try:
        return render_grid(model, compiled.robots, "svg").decode("utf-8")
    except RenderError:
        return None


def run_svg(run: Run) -> str | None:
    """The animated replay of a run, or None."""
    picture = _replay(run, "svg")
    return picture.decode("utf-8") if picture is not None else None


def run_html(run: Run) -> str | None:
    """The replay page in an ``<iframe>`` sized to it, or None."""
    page = _replay(run, "html")
    if page is None:
        return None
    size = re.search(rb'<svg [^>]*width="(\d+(?:\.\d+)?)" height="(\d+(?:\.\d+)?)"', page)
    width, height = (float(size.group(1)), float(size.group(2))) if size else (800.0, 600.0)
    document = html.escape(page.decode("utf-8"), quote=True)
    return (
        f'<iframe srcdoc="{document}" title="replay" style="border:0;width:100%;'
        f'max-width:{width + PANEL_WIDTH:.0f}px;height:{max(height, PANEL_HEIGHT) + 80:.0f}px"></iframe>'
    )


def _replay(run: Run, fmt: str) -> bytes | None:
    model = run.model
    if model is None or not _drawable(model) or not model.robots:
        return None
    try:
        return render_replay(model, robot_models(model), run, fmt)
    except (ValueError, DiagnosticError):  # a run that does not fit its spec: nothing to draw
        return None


def _drawable(model: Any) -> bool:
    w = model.warehouse
    return w is not None and w.rows * w.cols <= MAX_CELLS


def install() -> None:
    """Give the classes above their Jupyter pictures."""
    for cls in (Automaton, RobotModel):
        setattr(cls, "_repr_svg_", automaton_svg)
    setattr(Compiled, "_repr_svg_", compiled_svg)
    setattr(Run, "_repr_svg_", run_svg)
    setattr(Run, "_repr_html_", run_html)
