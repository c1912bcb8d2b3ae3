"""Names, includes, constants and checks: syntax tree -> :class:`Model`."""

from __future__ import annotations

from ..diagnostics import Diagnostic, DiagnosticError
from .check import check_file, check_text
from .model import Model

__all__ = ["Model", "load", "load_text", "check", "check_text"]


def load(path: str) -> Model:
    """The checked model of a file; :class:`DiagnosticError` with every error."""
    return _model_or_raise(*check_file(path))


def load_text(text: str, file: str = "<string>") -> Model:
    """The checked model of ``text``; includes are relative to ``file``."""
    return _model_or_raise(*check_text(text, file))


def check(path: str) -> tuple[Model | None, list[Diagnostic]]:
    """(model or None, every diagnostic sorted by position, warnings included)."""
    return check_file(path)


def _model_or_raise(model: Model | None, diagnostics: list[Diagnostic]) -> Model:
    """``model``, or :class:`DiagnosticError` with the errors (warnings left out)."""
    if model is None:
        raise DiagnosticError([d for d in diagnostics if d.severity == "error"] or diagnostics)
    return model
