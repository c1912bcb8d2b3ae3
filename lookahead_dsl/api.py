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



# --- online supervisor: step, run -------------------------------------------



# --- pictures: render automata, the grid, replays ---------------------------



# --- firmware ----------------------------------------------------------------
# generate_firmware(model, out_dir, transport=None, host=None, port=None,
# token=None) -> [Path]: DIR/robotK/main.py (EV3 MicroPython v2.0) and
# README.md per robot; docs/firmware.md, protocol in docs/protocol.md.

from .codegen import generate_firmware  # noqa: E402

__all__ += ["generate_firmware"]



# --- host --------------------------------------------------------------------

