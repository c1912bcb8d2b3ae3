"""Reading files and following ``include "other.des"``.

An include is relative to the including file.  Each file is read once (a
second include of the same file adds nothing); an include that leads back to
a file being read is a cycle (E103).  The statements of an included file
take the place of the include, and keep their own file in their positions.
"""

from __future__ import annotations

import codecs
import os

from ..diagnostics import Diagnostic, DiagnosticError, Span
from ..syntax import parse
from ..syntax.nodes import IncludeStmt, Statement
from .report import Report


def read_source(path: str, at: Span | None = None, written: str | None = None) -> str:
    """The text of ``path``; :class:`DiagnosticError` (E101/E102) if unreadable.
    ``at`` and ``written`` are the include that names it, and how."""
    try:
        data = open(path, "rb").read()
    except FileNotFoundError:
        if at is None:
            raise DiagnosticError(Diagnostic("E101", f"cannot find `{path}`", at)) from None
        raise DiagnosticError(Diagnostic(
            "E102", f"cannot find `{written or path}`: there is no {os.path.abspath(path)}", at,
            "an include is relative to the folder of the file that includes it; "
            "the checks stop here, as what it would define is missing")) from None
    except OSError as exc:
        raise DiagnosticError(Diagnostic("E101", f"cannot read `{path}`: {exc.strerror}", at)) from None
    if data.startswith(codecs.BOM_UTF8):  # a byte order mark (Windows editors) is not part of the text
        data = data[len(codecs.BOM_UTF8):]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[: exc.start].decode("utf-8", errors="replace")
        line = before.count("\n") + 1
        col = len(before) - (before.rfind("\n") + 1) + 1
        span = Span(path, line, col, line, col + 1)
        raise DiagnosticError(
            Diagnostic("E101", f"`{path}` is not UTF-8 text (byte 0x{data[exc.start]:02x})", span,
                       "save the file as UTF-8")
        ) from None


def gather(path: str, text: str, report: Report) -> list[Statement]:
    """All statements of ``path`` with its includes expanded, in order."""
    seen: set[str] = {os.path.normpath(path)}
    return _expand(path, text, report, [os.path.normpath(path)], seen)


def _expand(path: str, text: str, report: Report, stack: list[str], seen: set[str]) -> list[Statement]:
    out: list[Statement] = []
    for statement in parse(text, path).statements:
        if isinstance(statement, IncludeStmt):
            out.extend(_include(path, statement, report, stack, seen))
        else:
            out.append(statement)
    return out


def _include(path: str, statement: IncludeStmt, report: Report, stack: list[str],
             seen: set[str]) -> list[Statement]:
    at = statement.path_span
    base = os.path.dirname(path) if not path.startswith("<") else ""
    target = os.path.normpath(os.path.join(base, statement.path))
    if target in stack:
        chain = " -> ".join(stack[stack.index(target):] + [target])
        report.error("E103", f"include cycle: {chain}", at, "remove one of these includes")
        return []
    if target in seen:
        return []
    seen.add(target)
    try:
        text = read_source(target, at, statement.path)
    except DiagnosticError as exc:
        for d in exc.diagnostics:
            report.error(d.code, d.message, d.span, d.hint)
        return []
    return _expand(target, text, report, stack + [target], seen)
