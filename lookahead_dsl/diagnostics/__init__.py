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

Whatever a diagnostic quotes may come from a hostile file: control
characters are escaped and a quoted word is cut to :data:`MAX_QUOTED`
characters when the diagnostic is made.  :func:`read_limited` is the one way
the readers open a file: regular files of at most :data:`MAX_FILE_BYTES`.
"""

from __future__ import annotations

import difflib
import os
import re
import stat
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Collection, Iterable, Sequence

from .codes import CODES

MAX_FILE_BYTES = 16 * 1024 * 1024  # 16 MiB, every file a reader opens
MAX_QUOTED = 80  # characters of a word quoted in a message
_QUOTED = re.compile(r"`([^`]*)`")
_NOT_ASCII_TEXT = re.compile(r"[^\x20-\x7e]")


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
        # frozen: the cleaned texts replace the given ones once, here
        object.__setattr__(self, "message", _clean(self.message))
        if self.hint is not None:
            object.__setattr__(self, "hint", _clean(self.hint))
        if self.notes:
            object.__setattr__(self, "notes", tuple((span, _clean(text)) for span, text in self.notes))

    def sort_key(self) -> tuple:
        s = self.span
        return (s.file, s.line, s.col, self.code) if s else ("", 0, 0, self.code)

    def render(self, source: str | None = None) -> str:
        """The diagnostic as text; ``source`` is the file's text, if known."""
        head = f"{self.severity}[{self.code}]: {self.message}"
        lines = [f"{_escaped(str(self.span))}: {head}" if self.span else head]
        if self.span is not None and source is not None:
            lines += _excerpt(source, self.span)
        for span, text in self.notes:
            lines.append(f"{_escaped(str(span))}: note: {text}")
            if source is not None and span.file == (self.span.file if self.span else None):
                lines += _excerpt(source, span)
        if self.hint:
            lines.append(f"help: {self.hint}")
        return "\n".join(lines)


def shown(text: str, width: int = MAX_QUOTED) -> str:
    """``text`` fit to quote in a message: control characters escaped
    (``\\x1b``); longer than ``width`` characters, its start and its end
    around a ``…`` (a path keeps its file name), ``width`` characters in all.

    >>> print(shown("a\\x1bb"), shown("x" * 60 + "y" * 60))
    a\\x1bb xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx…yyyyyyyyyyyyyyyyyyyyyyyyyy
    """
    if len(text) <= width:
        return _escaped(text)
    tail = (width - 1) // 3
    return _escaped(text[: width - 1 - tail]) + "…" + _escaped(text[-tail:])


def _escaped(text: str) -> str:
    """``text`` with every character that is not printable (controls, bidi
    overrides, line separators) written as its escape."""
    return _NOT_ASCII_TEXT.sub(_escape_one, text)


def _escape_one(m: re.Match) -> str:
    c = m.group()
    return c if c.isprintable() else repr(c)[1:-1]


def _clean(text: str) -> str:
    """A message with every quoted word :func:`shown` and no control character."""
    return _escaped(_QUOTED.sub(lambda m: "`" + shown(m.group(1)) + "`", text))


@lru_cache(maxsize=8)
def _lines(source: str) -> list[str]:
    """The lines of a source, split once however many diagnostics quote it."""
    return source.splitlines()


def _excerpt(source: str, span: Span) -> list[str]:
    text_lines = _lines(source)
    if not 1 <= span.line <= len(text_lines):
        return []
    line, col = text_lines[span.line - 1], span.col
    gutter = f"{span.line:>4} | "
    width = 1
    if span.end_line == span.line and span.end_col > span.col:
        width = span.end_col - span.col
    if len(line) > _EXCERPT_WIDTH:  # a very long line: show a window around the column
        start = max(0, min(col - 1 - _EXCERPT_WIDTH // 2, len(line) - _EXCERPT_WIDTH))
        end = start + _EXCERPT_WIDTH
        line = ("…" if start else "") + line[start:end] + ("…" if end < len(line) else "")
        col = col - start + (1 if start else 0)
    # Control characters from a binary file would steer the terminal: show them as U+FFFD.
    text = "".join(c if c.isprintable() else "\ufffd" for c in line.expandtabs(1))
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
    if isinstance(choices, Collection) and len(choices) > MAX_SUGGESTION_POOL:
        return None
    # difflib's ratio (2 * matches / total length) reaches 0.6 only when the
    # longer word is at most 7/3 of the shorter: skip the rest unread, so a
    # huge word costs nothing.
    near = {c for c in choices if 3 * len(c) <= 7 * len(word) and 3 * len(word) <= 7 * len(c)}
    if not near:
        return None
    close = difflib.get_close_matches(word, sorted(near), n=1, cutoff=0.6)
    return f"did you mean `{close[0]}`?" if close else None


# Past this many names a did-you-mean is not worth its time (and no one
# mistypes one name of a hundred thousand expecting a hint).
MAX_SUGGESTION_POOL = 5_000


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


# --- reading files within the limits -----------------------------------------


class FileRefused(Exception):
    """A file a reader does not open: not a regular file, or too large.

    ``str(exc)`` says why, as the end of a sentence that starts with the
    file's name: ``is a FIFO (named pipe), not a regular file``.
    """


def read_limited(path: str | os.PathLike, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    The file type is checked before the file is opened (a FIFO would block,
    ``/dev/zero`` never ends) and again on the open file; at most
    ``limit + 1`` bytes are read.  Raises :class:`FileRefused` for a
    directory, device, FIFO or socket or a file over ``limit`` bytes, and
    ``OSError`` (``FileNotFoundError``, ...) as ``open`` does.
    """
    _regular(os.stat(path), limit)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0)
    fd = os.open(path, flags)
    try:
        _regular(os.fstat(fd), limit)  # the file opened is the file checked
        chunks, left = [], limit + 1
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > limit:
        raise FileRefused(f"is larger than {size_text(limit)}, the limit for a file")
    return data


def size_text(n: int) -> str:
    """``16 MiB``, ``512 KiB`` or ``100 bytes``."""
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size and n % size == 0:
            return f"{n // size} {unit}"
    return f"{n:,} bytes"


_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _regular(st: os.stat_result, limit: int) -> None:
    if not stat.S_ISREG(st.st_mode):
        kind = next((what for test, what in _KINDS if test(st.st_mode)), "not a plain file")
        raise FileRefused(f"is {kind}, not a regular file")
    if st.st_size > limit:
        raise FileRefused(f"is larger than {size_text(limit)} ({st.st_size:,} bytes), the limit for a file")
