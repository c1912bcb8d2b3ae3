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

from .semantics import check, load, load_text  # noqa: E402
from .semantics.evaluate import evaluate  # noqa: E402
from .semantics.model import Model  # noqa: E402
from .syntax import format_text  # noqa: E402

__all__ += ["Model", "check", "load", "load_text", "format_text", "evaluate"]


# --- warehouse compiler: robot models, plant, spec, offline supervisor ------



# --- online supervisor: step, run -------------------------------------------



# --- pictures: render automata, the grid, replays ---------------------------



# --- firmware ----------------------------------------------------------------



# --- host --------------------------------------------------------------------

