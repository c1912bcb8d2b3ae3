"""``lookahead fmt FILE [--write|--check]``: print, rewrite or check the canonical layout."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..semantics.files import read_source
from ..syntax import format_text
from . import _output


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser("fmt", help="format .des files canonically")
    p.add_argument("files", nargs="+", metavar="FILE", help=".des files to format")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help="rewrite the files in place")
    mode.add_argument("--check", action="store_true", help="exit 1 if a file is not formatted")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    status = 0
    for path in args.files:
        text = read_source(path)
        formatted = format_text(text, path)
        if args.check:
            if formatted != text:
                print(f"{path}: not formatted (run `lookahead fmt --write {path}`)", file=sys.stderr)
                status = 1
        elif args.write:
            if formatted != text:
                Path(path).write_text(formatted, encoding="utf-8")
                print(f"{path}: formatted", file=sys.stderr)
        else:
            sys.stdout.write(formatted)
    return status
