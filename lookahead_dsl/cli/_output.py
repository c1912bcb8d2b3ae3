"""Printing helpers shared by the sub-commands."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, Sequence

from ..diagnostics import Diagnostic, summary

_sources: dict[str, str] = {}


def source_of(path: str) -> str | None:
    """The text of a file named in a diagnostic (cached), or None."""
    if path not in _sources:
        try:
            _sources[path] = Path(path).read_text(encoding="utf-8", errors="replace")
        except OSError:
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
