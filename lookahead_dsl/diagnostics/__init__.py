"""Diagnostics shared by every stage: a position, a code, a message, a hint.

Rendered the way compilers print them::

    specs/x.des:14:9: error[E201]: unknown robot 4 (robots are 1, 2, 3)
       14 | at step 40 robot 4 { start 10 }
          |                  ^
    help: did you mean robot 1?

Stages never print; they return or raise :class:`Diagnostic` objects and the
command line renders them.  Every code is in the one catalogue,
:mod:`lookahead_dsl.diagnostics.codes`; a diagnostic with any other code is
refused where it is made.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Iterable, Sequence

from .codes import CODES


@dataclass(frozen=True, order=True)
class Span:
    """A 1-based position in a file; ``end_col`` is exclusive."""

    file: str
    line: int
    col: int
    end_line: int = 0
    end_col: int = 0

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(frozen=True)
class Diagnostic:
    code: str
    message: str
    span: Span | None = None
    hint: str | None = None
    severity: str = "error"  # "error" or "warning"
    notes: tuple[tuple[Span, str], ...] = field(default=())

    def __post_init__(self) -> None:
        if self.code not in CODES:
            raise KeyError(f"diagnostic code {self.code} is not in the catalogue (diagnostics/codes.py)")

    def sort_key(self) -> tuple:
        s = self.span
        return (s.file, s.line, s.col, self.code) if s else ("", 0, 0, self.code)

    def render(self, source: str | None = None) -> str:
        """The diagnostic as text; ``source`` is the file's text, if known."""
        head = f"{self.severity}[{self.code}]: {self.message}"
        lines = [f"{self.span}: {head}" if self.span else head]
        if self.span is not None and source is not None:
            lines += _excerpt(source, self.span)
        for span, text in self.notes:
            lines.append(f"{span}: note: {text}")
            if source is not None and span.file == (self.span.file if self.span else None):
                lines += _excerpt(source, span)
        if self.hint:
            lines.append(f"help: {self.hint}")
        return "\n".join(lines)


def _excerpt(source: str, span: Span) -> list[str]:
    text_lines = source.splitlines()
    if not 1 <= span.line <= len(text_lines):
        return []
    # Control characters from a binary file would steer the terminal: show them as U+FFFD.
    text = "".join(c if c.isprintable() else "\ufffd" for c in text_lines[span.line - 1].expandtabs(1))
    gutter = f"{span.line:>4} | "
    width = 1
    if span.end_line == span.line and span.end_col > span.col:
        width = span.end_col - span.col
    col = span.col
    if len(text) > _EXCERPT_WIDTH:  # a very long line: show a window around the column
        start = max(0, min(col - 1 - _EXCERPT_WIDTH // 2, len(text) - _EXCERPT_WIDTH))
        end = start + _EXCERPT_WIDTH
        text = ("…" if start else "") + text[start:end] + ("…" if end < len(text) else "")
        col = col - start + (1 if start else 0)
    width = max(1, min(width, len(text) - col + 2))
    underline = " " * (col - 1) + "^" + "~" * (width - 1)
    return [gutter + text, " " * (len(gutter) - 2) + "| " + underline]


_EXCERPT_WIDTH = 160


class DiagnosticError(Exception):
    """Raised by a stage that cannot go on; carries one or more diagnostics."""

    def __init__(self, diagnostics: Diagnostic | Sequence[Diagnostic]):
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics = sorted(diagnostics, key=Diagnostic.sort_key)
        super().__init__("\n".join(d.render() for d in self.diagnostics))


def did_you_mean(word: str, choices: Iterable[str]) -> str | None:
    """A ``did you mean`` hint for a misspelled name, or ``None``.

    >>> did_you_mean("optimstic", ["optimistic", "conservative"])
    'did you mean `optimistic`?'
    """
    close = difflib.get_close_matches(word, sorted(set(choices)), n=1, cutoff=0.6)
    return f"did you mean `{close[0]}`?" if close else None


def summary(diagnostics: Sequence[Diagnostic]) -> str:
    """``2 errors, 1 warning`` style summary line."""
    errors = sum(d.severity == "error" for d in diagnostics)
    warnings = len(diagnostics) - errors
    parts = []
    if errors:
        parts.append(f"{errors} error{'s' if errors != 1 else ''}")
    if warnings:
        parts.append(f"{warnings} warning{'s' if warnings != 1 else ''}")
    return ", ".join(parts) or "no problems"
