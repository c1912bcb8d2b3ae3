"""The public Python API, for notebooks and scripts; the CLI uses it too.

Each stage contributes its entry points in its own section below; everything
not listed in ``__all__`` is internal.
"""

from __future__ import annotations

from .automata.automaton import Automaton, Event
from .diagnostics import Diagnostic, DiagnosticError

__all__ = ["Automaton", "Event", "Diagnostic", "DiagnosticError"]

# --- automata kernel (sync, supcon, truncate, ...) --------------------------



# --- files: TCT ADS, DOT, libFAUDES .gen ------------------------------------



# --- language: load, check, format ------------------------------------------



# --- warehouse compiler: robot models, plant, spec, offline supervisor ------

from .warehouse.plant import (  # noqa: E402
    DEFAULT_BUDGET,
    Compiled,
    compile_warehouse,
    mutex_spec,
    plant_of,
    state_cells,
)
from .warehouse.robots import RobotModel, robot_model, robot_models  # noqa: E402

# JSON automata (written by ``lookahead build --format json``).
from .export.json import automaton_from_json, automaton_json  # noqa: E402

__all__ += [
    "automaton_from_json",
    "automaton_json",
    "DEFAULT_BUDGET",
    "Compiled",
    "RobotModel",
    "compile_warehouse",
    "mutex_spec",
    "plant_of",
    "robot_model",
    "robot_models",
    "state_cells",
]


# --- online supervisor: step, run -------------------------------------------



# --- pictures: render automata, the grid, replays ---------------------------

from .export.grid import grid_dot  # noqa: E402
from .export.render import RenderError, automaton_dot, render_automaton, render_grid  # noqa: E402

__all__ += ["RenderError", "automaton_dot", "grid_dot", "render_automaton", "render_grid"]


# --- firmware ----------------------------------------------------------------



# --- host --------------------------------------------------------------------

