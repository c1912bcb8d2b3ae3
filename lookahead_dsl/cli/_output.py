"""Printing helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Callable, Sequence

from ..diagnostics import Diagnostic, FileRefused, read_limited, summary

WRITE_HINT = "check that the output folder exists, is a folder, and can be written"

_sources: dict[str, str] = {}


def source_of(path: str) -> str | None:
    """The text of a file named in a diagnostic (cached), or None (also for a
    file the readers refuse: a device, a FIFO, one over 16 MiB)."""
    if path not in _sources:
        try:
            _sources[path] = read_limited(path).decode("utf-8-sig", errors="replace")
        except (OSError, FileRefused):
            return None
    return _sources[path]


def print_diagnostics(diags: Sequence[Diagnostic], file=None) -> None:
    file = file or sys.stderr
    for d in sorted(diags, key=Diagnostic.sort_key):
        src = source_of(d.span.file) if d.span else None
        print(d.render(src), file=file)
    if len(diags) > 1 or any(d.severity == "error" for d in diags):
        print(summary(diags), file=file)


def print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, sort_keys=False)
    sys.stdout.write("\n")


def write_error(exc: OSError, path: object = None) -> Diagnostic:
    """E901 for a file the command could not write (``path`` if ``exc`` names none)."""
    name = exc.filename if exc.filename is not None else path
    reason = exc.strerror or str(exc)
    where = f" `{name}`" if name is not None else ""
    return Diagnostic("E901", f"cannot write{where}: {reason}", None, WRITE_HINT)


def positive_number(what: str, low: int = 1) -> Callable[[str], int]:
    """An argparse ``type`` for a whole number of at least ``low`` (``2_000_000``
    and ``2,000,000`` are read too); ``what`` names it in the error."""

    def parse(text: str) -> int:
        try:
            value = int(text.replace("_", "").replace(",", ""))
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{what} must be at least {low}")
        return value

    return parse


def port_number(any_port: bool) -> Callable[[str], int]:
    """An argparse ``type`` for a TCP port, 1..65535 (0 too when ``any_port``:
    let the system choose)."""
    low = 0 if any_port else 1

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
        if not low <= value < 65536:
            raise argparse.ArgumentTypeError(f"a port is {low}..65535, not {value}")
        return value

    return parse


def usage_error(command: str, message: str) -> int:
    """Print a usage error the way argparse does; exit code 2."""
    print(f"lookahead {command}: error: {message}", file=sys.stderr)
    return 2
