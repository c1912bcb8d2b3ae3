"""Collecting diagnostics during the checks: never raise, collect, sort, report once."""

from __future__ import annotations

from typing import Callable, Iterable

from ..diagnostics import Diagnostic, Span, did_you_mean
from ..diagnostics.codes import FAMILY

# Did-you-mean hints per check: each looks through a list of names, so a file
# of 100,000 unknown names must not make a quadratic search of them.
MAX_SUGGESTIONS = 100


class Report:
    """A list of diagnostics in the making; every code must be one of the language's."""

    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []
        self.expanded = 0  # cells of the spec's lists expanded so far (values.reserve)
        self.suggestions = 0

    def suggest(self, word: str, choices: Iterable[str] | Callable[[], Iterable[str]]) -> str | None:
        """:func:`did_you_mean` for the first :data:`MAX_SUGGESTIONS` asked, then None
        (``choices`` may be a function that lists them, called only then)."""
        if self.suggestions >= MAX_SUGGESTIONS:
            return None
        self.suggestions += 1
        return did_you_mean(word, choices() if callable(choices) else choices)

    def error(
        self,
        code: str,
        message: str,
        span: Span | None,
        hint: str | None = None,
        notes: tuple[tuple[Span, str], ...] = (),
    ) -> None:
        self._add(Diagnostic(code, message, span, hint, "error", tuple(notes)))

    def warning(
        self,
        code: str,
        message: str,
        span: Span | None,
        hint: str | None = None,
        notes: tuple[tuple[Span, str], ...] = (),
    ) -> None:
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
