"""Reading files and following ``include "other.des"``.

An include is relative to the including file.  Each file is read once (a
second include of the same file adds nothing, also by another path or a
symbolic link); an include that leads back to a file being read is a cycle
(E103).  The statements of an included file
take the place of the include, and keep their own file in their positions.

Limits: a file is a regular file of at most 16 MiB (E101: no directory,
device or FIFO); includes nest at most :data:`MAX_INCLUDE_DEPTH` deep (E115);
a spec and its includes hold at most ``syntax.MAX_TOKENS`` tokens (E007).
The walk keeps its own stack, so no chain of includes is too long for it.
"""

from __future__ import annotations

import codecs
import os
from typing import Iterator

from ..diagnostics import MAX_FILE_BYTES, Diagnostic, DiagnosticError, FileRefused, Span, read_limited
from ..syntax import MAX_TOKENS, parse
from ..syntax.nodes import IncludeStmt, Statement
from .report import Report

MAX_INCLUDE_DEPTH = 64


def read_source(path: str, at: Span | None = None, written: str | None = None) -> str:
    """The text of ``path``; :class:`DiagnosticError` (E101/E102) if unreadable.
    ``at`` and ``written`` are the include that names it, and how."""
    try:
        data = read_limited(path, MAX_FILE_BYTES)
    except FileNotFoundError:
        if at is None:
            raise DiagnosticError(Diagnostic("E101", f"cannot find `{path}`", at)) from None
        raise DiagnosticError(
            Diagnostic(
                "E102",
                f"cannot find `{written or path}`: there is no {os.path.abspath(path)}",
                at,
                "an include is relative to the folder of the file that includes it; "
                "the checks stop here, as what it would define is missing",
            )
        ) from None
    except FileRefused as exc:
        raise DiagnosticError(
            Diagnostic("E101", f"cannot read `{path}`: it {exc}", at, "a spec is a text file of at most 16 MiB")
        ) from None
    except OSError as exc:
        raise DiagnosticError(Diagnostic("E101", f"cannot read `{path}`: {exc.strerror}", at)) from None
    if data.startswith(codecs.BOM_UTF8):  # a byte order mark (Windows editors) is not part of the text
        data = data[len(codecs.BOM_UTF8) :]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[: exc.start].decode("utf-8", errors="replace")
        line = before.count("\n") + 1
        col = len(before) - (before.rfind("\n") + 1) + 1
        span = Span(path, line, col, line, col + 1)
        raise DiagnosticError(
            Diagnostic(
                "E101", f"`{path}` is not UTF-8 text (byte 0x{data[exc.start]:02x})", span, "save the file as UTF-8"
            )
        ) from None


class _Walk:
    """The files being read, innermost last, and what has been read so far.

    A file is known by its real path (symbolic links resolved) and named by
    the path the includes give it.
    """

    def __init__(self, report: Report) -> None:
        self.report = report
        self.stack: list[tuple[str, str, Iterator[Statement]]] = []  # (real path, name, statements)
        self.seen: set[str] = set()
        self.tokens = 0

    def open(self, name: str, text: str, shown: str) -> None:
        """Parse ``text`` (the file ``name``, called ``shown`` in positions) and read it next."""
        tree = parse(text, shown, max_tokens=MAX_TOKENS - self.tokens)
        self.tokens += tree.tokens
        real = _real(name)
        self.seen.add(real)
        self.stack.append((real, name, iter(tree.statements)))

    def include(self, statement: IncludeStmt) -> None:
        """Follow an include of the innermost file (or report why not)."""
        at = statement.path_span
        path = self.stack[-1][1]
        base = os.path.dirname(path) if not path.startswith("<") else ""
        target = os.path.normpath(os.path.join(base, statement.path))
        real = _real(target)
        reals = [r for r, _, _ in self.stack]
        if real in reals:
            chain = " -> ".join([n for _, n, _ in self.stack[reals.index(real) :]] + [target])
            self.report.error("E103", f"include cycle: {chain}", at, "remove one of these includes")
            return
        if real in self.seen:
            return
        if len(self.stack) > MAX_INCLUDE_DEPTH:
            self.report.error(
                "E115",
                f"includes nest more than {MAX_INCLUDE_DEPTH} deep: `{target}` is not read",
                at,
                f"include the files from fewer levels (the chain starts at {self.stack[0][1]})",
            )
            return
        self.seen.add(real)
        try:
            text = read_source(target, at, statement.path)
        except DiagnosticError as exc:
            for d in exc.diagnostics:
                self.report.error(d.code, d.message, d.span, d.hint)
            return
        self.open(target, text, target)


def _real(path: str) -> str:
    """The file's identity: its real path (a name like ``<string>`` as it is)."""
    return path if path.startswith("<") else os.path.realpath(path)


def gather(path: str, text: str, report: Report) -> list[Statement]:
    """All statements of ``path`` with its includes expanded, in order.

    A syntax error in any file raises :class:`DiagnosticError`.
    """
    walk = _Walk(report)
    walk.open(os.path.normpath(path), text, path)
    out: list[Statement] = []
    while walk.stack:
        statement = next(walk.stack[-1][2], None)
        if statement is None:
            walk.stack.pop()
        elif isinstance(statement, IncludeStmt):
            walk.include(statement)
        else:
            out.append(statement)
    return out
