"""Bounded reads of the files the readers take: a regular file, at most a
given size, decoded as UTF-8 (else Latin-1, libFAUDES' XML encoding).

A FIFO, a device or a directory is refused before anything is read (opened
without blocking), and no more than ``limit + 1`` bytes are ever read.
"""

from __future__ import annotations

import codecs
from pathlib import Path

from ..diagnostics import MAX_FILE_BYTES, Diagnostic, DiagnosticError, FileRefused, read_limited

__all__ = ["MAX_FILE_BYTES", "read_text"]


def read_text(path: str | Path, limit: int = MAX_FILE_BYTES, hint: str = "check the file name") -> str:
    """The text of ``path`` (UTF-8, else Latin-1, libFAUDES' XML encoding), read
    with :func:`~lookahead_dsl.diagnostics.read_limited`; :class:`DiagnosticError`
    E901 when it cannot be read, is not a regular file or is larger than ``limit``."""
    try:
        data = read_limited(path, limit)
    except FileRefused as exc:
        raise _error(f"cannot read {path}: it {exc}", hint) from None
    except OSError as exc:
        raise _error(f"cannot read {path}: {exc.strerror or exc}", hint) from None
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8) :]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _error(message: str, hint: str) -> DiagnosticError:
    return DiagnosticError(Diagnostic("E901", message, None, hint))
