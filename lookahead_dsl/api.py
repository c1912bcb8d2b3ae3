"""The public Python API, for notebooks and scripts; the CLI uses it too.

Each stage contributes its entry points here; everything else is internal.
"""

from __future__ import annotations

from .automata.automaton import Automaton, Event
from .diagnostics import Diagnostic, DiagnosticError

__all__ = ["Automaton", "Event", "Diagnostic", "DiagnosticError"]
