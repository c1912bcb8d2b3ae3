"""Collecting diagnostics during the checks: never raise, collect, sort, report once."""

from __future__ import annotations

from ..diagnostics import Diagnostic, Span
from ..diagnostics.codes import FAMILY


class Report:
    """A list of diagnostics in the making; every code must be one of the language's."""

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []

    def error(self, code: str, message: str, span: Span | None, hint: str | None = None,
              notes: tuple[tuple[Span, str], ...] = ()) -> None:
        self._add(Diagnostic(code, message, span, hint, "error", tuple(notes)))

    def warning(self, code: str, message: str, span: Span | None, hint: str | None = None,
                notes: tuple[tuple[Span, str], ...] = ()) -> None:
        self._add(Diagnostic(code, message, span, hint, "warning", tuple(notes)))

    def _add(self, diagnostic: Diagnostic) -> None:
        if FAMILY[diagnostic.code] != "language":
            raise KeyError(f"diagnostic code {diagnostic.code} is not one of the language's (diagnostics/codes.py)")
        self.diagnostics.append(diagnostic)

    @property
    def has_errors(self) -> bool:
        return any(d.severity == "error" for d in self.diagnostics)

    def sorted(self) -> list[Diagnostic]:
        unique = {(d.sort_key(), d.message, d.severity): d for d in self.diagnostics}
        return sorted(unique.values(), key=Diagnostic.sort_key)
