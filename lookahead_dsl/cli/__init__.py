"""The ``lookahead`` command line: the only place that prints or exits.

Each sub-command lives in its own module here with ``register(subparsers)``
(adds its parser and sets ``func``) and returns an exit code: 0 success,
1 errors in the spec or a blocked run, 2 bad usage.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Any, Sequence

from ..diagnostics import DiagnosticError
from . import _output

# Sub-command modules, in the order ``--help`` lists them.
COMMANDS = ("check", "fmt", "build", "synth", "run", "sweep", "render", "firmware", "serve", "tct", "imports")


class MissingCommand(ImportError):
    """A sub-command's module is not installed: a broken installation, said
    out loud rather than leaving the command out of ``--help``."""

    def __init__(self, name: str, cause: ModuleNotFoundError) -> None:
        super().__init__(f"the `{name}` command is missing from this installation ({cause}): reinstall lookahead-dsl")
        self.command = name


def parser() -> argparse.ArgumentParser:
    """The command line's parser; :class:`MissingCommand` when a module is gone."""
    p = argparse.ArgumentParser(
        prog="lookahead",
        description="Supervisory control of discrete-event systems and the "
        "online limited-lookahead supervisor for warehouse robots.",
    )
    p.add_argument("--version", action=_Version, help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise MissingCommand(name, exc) from None
        module.register(sub)
    return p


class _Version(argparse.Action):
    """``--version``: the installed version, looked up only when asked for
    (reading the distribution's metadata costs more than the rest of start-up)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        from .. import __version__

        print(f"lookahead {__version__}")
        parser.exit()


def main(argv: Sequence[str] | None = None) -> int:
    try:
        p = parser()
    except MissingCommand as exc:
        print(f"lookahead: error: {exc}", file=sys.stderr)
        return 1
    args = p.parse_args(argv)
    if not getattr(args, "func", None):
        p.print_help(sys.stderr)
        return 2
    try:
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
        return status
    except DiagnosticError as exc:
        _output.print_diagnostics(exc.diagnostics)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`| head`): stop quietly
        _quiet_stdout()
        return 0
    except OSError as exc:  # an output path that cannot be written
        _output.print_diagnostics([_output.write_error(exc)])
        return 1


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so the exit's flush finds no closed pipe."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a file (tests redirect it)
        pass


def entry() -> None:
    sys.exit(main())
