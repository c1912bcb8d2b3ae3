"""Bounded reads of the files the readers take: a regular file, at most a
given size, decoded as UTF-8 (else Latin-1, libFAUDES' XML encoding).

A FIFO, a device or a directory is refused before anything is read (opened
without blocking), and no more than ``limit + 1`` bytes are ever read.
"""

from __future__ import annotations

import codecs
import os
import stat
from pathlib import Path

from ..diagnostics import Diagnostic, DiagnosticError

MAX_FILE_BYTES = 16 * 1024 * 1024  # 16 MiB


def read_limited(path: str | Path, limit: int = MAX_FILE_BYTES, hint: str = "check the file name") -> str:
    """The text of ``path``; :class:`DiagnosticError` E901 when it cannot be
    read, is not a regular file or is larger than ``limit`` bytes."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise _error(f"cannot read {path}: {exc.strerror or exc}", hint) from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise _error(f"cannot read {path}: not a regular file", hint)
    with os.fdopen(fd, "rb") as f:
        try:
            data = f.read(limit + 1)
        except OSError as exc:
            raise _error(f"cannot read {path}: {exc.strerror or exc}", hint) from None
    if len(data) > limit:
        raise _error(f"{path} is larger than {limit // (1024 * 1024)} MiB", "split the model, or read it "
                     "with the tool that wrote it")
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8):]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _error(message: str, hint: str) -> DiagnosticError:
    return DiagnosticError(Diagnostic("E901", message, None, hint))
