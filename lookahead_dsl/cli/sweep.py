"""``lookahead sweep SPEC... -o DIR``: every combination of the settings, on a Dask cluster.

Each flag takes a comma-separated list; every combination (times the seeds
of the choice policy, the robot counts and the specs) is one run.  Writes
DIR/results.csv, DIR/summary.csv and the plots (docs/online.md).  Exit 0
when every run is in results.csv, 1 for errors in a spec, a run that failed
or a cluster that cannot be reached, 2 on bad usage (also another sweep's
folder).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path
from typing import Callable

from ..semantics.options import ATTITUDES, CHOICES, GUARDS, READINGS
from . import _output
from .progress import ProgressBar

EXTRA_HINT = "install the sweep extra: pip install 'lookahead-dsl[sweep]'"
SWEEP_LIBRARIES = ("dask", "distributed", "matplotlib")


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="run every combination of settings over specs and seeds (Dask), with tables and plots",
        description="Run the online supervisor for every combination of the listed settings "
        "(comma-separated lists), on a local Dask cluster or an existing one; write "
        "DIR/results.csv (one row per run), DIR/summary.csv and plots. A second call with the "
        "same DIR and arguments runs only what is missing.",
    )
    p.add_argument("specs", nargs="*", metavar="SPEC", help=".des specs with a warehouse")
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="the sweep's folder")
    p.add_argument("--lookahead", type=_numbers("the lookahead", 1), metavar="N,...")
    p.add_argument("--attitude", type=_words(ATTITUDES), metavar=_choices(ATTITUDES))
    p.add_argument("--reading", type=_words(READINGS), metavar=_choices(READINGS))
    p.add_argument("--choice", type=_words(CHOICES), metavar=_choices(CHOICES))
    p.add_argument("--guard", type=_words(GUARDS), metavar=_choices(GUARDS))
    p.add_argument(
        "--grow", type=_numbers("the lookahead bound", 0), metavar="M,...", help="variable lookahead bounds (0: off)"
    )
    p.add_argument("--decompose", type=_switches, metavar="on,off")
    p.add_argument(
        "--robots",
        type=_numbers("the number of robots", 1),
        metavar="n,...",
        help="keep robots 1..n of each spec (with --instances: robots per instance)",
    )
    p.add_argument(
        "--seeds",
        type=_output.positive_number("the number of seeds"),
        metavar="K",
        help="run seeds 0..K-1 of the choice policy (default: the spec's seed)",
    )
    p.add_argument(
        "--slack",
        type=_numbers("the slack", 0),
        metavar="K,...",
        help="path variants of each spec: 0 = shortest paths, K = paths up to K moves longer",
    )
    p.add_argument(
        "--instances",
        type=_output.positive_number("the number of instances"),
        metavar="K",
        help="also run K seeded random warehouses per --robots value",
    )
    p.add_argument(
        "--grid", type=_grid, default=(6, 8), metavar="ROWSxCOLS", help="the random warehouses' size (default 6x8)"
    )
    p.add_argument(
        "--budget",
        type=_output.positive_number("the budget"),
        metavar="STATES",
        help="the largest window product explored at one state (default: 2,000,000)",
    )
    p.add_argument(
        "--workers",
        type=_output.positive_number("the number of workers"),
        metavar="W",
        help="worker processes of the local cluster (default: one per CPU)",
    )
    p.add_argument(
        "--scheduler",
        type=_address,
        metavar="ADDRESS",
        help="use the Dask scheduler at ADDRESS (tcp://HOST:PORT) instead of a local cluster",
    )
    p.set_defaults(func=run)


def _choices(values: tuple[str, ...]) -> str:
    return ",".join(values)


def _items(text: str) -> list[str]:
    items = [t.strip() for t in text.split(",")]
    if not all(items):
        raise argparse.ArgumentTypeError(f"an empty entry in {text!r}")
    return items


def _numbers(what: str, low: int) -> Callable[[str], tuple[int, ...]]:
    one = _output.positive_number(what, low)
    return lambda text: tuple(dict.fromkeys(one(t) for t in _items(text)))


def _words(allowed: tuple[str, ...]) -> Callable[[str], tuple[str, ...]]:
    def parse(text: str) -> tuple[str, ...]:
        for word in _items(text):
            if word not in allowed:
                raise argparse.ArgumentTypeError(f"invalid choice: {word!r} (choose from {', '.join(allowed)})")
        return tuple(dict.fromkeys(_items(text)))

    return parse


def _switches(text: str) -> tuple[bool, ...]:
    values = {"on": True, "off": False}
    for word in _items(text):
        if word not in values:
            raise argparse.ArgumentTypeError(f"invalid choice: {word!r} (choose from on, off)")
    return tuple(dict.fromkeys(values[w] for w in _items(text)))


def _grid(text: str) -> tuple[int, int]:
    rows, sep, cols = text.lower().partition("x")
    if not sep or not rows.isdigit() or not cols.isdigit() or not (3 <= int(rows) <= 64 and 1 <= int(cols) <= 64):
        raise argparse.ArgumentTypeError(f"not ROWSxCOLS with 3..64 rows and 1..64 columns: {text!r}")
    return int(rows), int(cols)


def _address(text: str) -> str:
    """A scheduler's address: tcp://HOST:PORT (or tls://)."""
    scheme, sep, rest = text.partition("://")
    host, colon, port = rest.rpartition(":")
    if (
        not sep
        or scheme not in ("tcp", "tls")
        or not colon
        or not host
        or not port.isdigit()
        or not 0 < int(port) < 65536
        or any(c.isspace() or c == "/" for c in host)
    ):
        raise argparse.ArgumentTypeError(f"not tcp://HOST:PORT: {text!r}")
    return text


def _usage(message: str) -> int:
    return _output.usage_error("sweep", message)


def run(args: argparse.Namespace) -> int:
    if not args.specs and not args.instances:
        return _usage("give a SPEC or --instances K")
    if args.scheduler and args.workers:
        return _usage("--workers is for the local cluster; an existing one (--scheduler) has its own")
    try:
        sweep = importlib.import_module("lookahead_dsl.sweep")
    except ModuleNotFoundError as exc:
        if (exc.name or "").split(".")[0] not in SWEEP_LIBRARIES:
            raise
        print(f"lookahead sweep: error: {exc.name} is not installed\nhelp: {EXTRA_HINT}", file=sys.stderr)
        return 1
    plan = sweep.SweepArgs(
        specs=tuple(args.specs),
        instances=args.instances or 0,
        grid=args.grid,
        robots=args.robots,
        lookahead=args.lookahead,
        attitude=args.attitude,
        reading=args.reading,
        choice=args.choice,
        guard=args.guard,
        grow=args.grow,
        decompose=args.decompose,
        seeds=args.seeds,
        slack=args.slack,
        budget=args.budget,
    )
    try:
        sources = sweep.load_sources(plan)
    except ValueError as exc:
        return _usage(str(exc))
    workers = args.workers or os.cpu_count() or 1
    with ProgressBar() as bar:
        try:
            result = sweep.run_sweep(plan, sources, Path(args.output), workers, args.scheduler, bar.update)
        except sweep.SweepRefused as exc:
            return _usage(f"{exc}\nhelp: give another -o DIR, or the arguments of the sweep in it")
        except sweep.SchedulerUnreachable as exc:
            print(
                f"lookahead sweep: error: {exc}\nhelp: start one with `dask scheduler` and "
                "`dask worker ADDRESS`, or leave --scheduler out for a local cluster",
                file=sys.stderr,
            )
            return 1
        except sweep.ClusterLost as exc:
            print(
                f"lookahead sweep: error: {exc}; the runs finished are kept in {args.output}/results.csv\n"
                "help: run the same command again to run the rest",
                file=sys.stderr,
            )
            return 1
    counts = ", ".join(f"{result.outcomes[o]} {o}" for o in sorted(result.outcomes))
    print(f"{result.runs} runs ({result.ran} run now, {result.runs - result.ran} already in {result.folder}): {counts}")
    print("wrote " + ", ".join(str(f) for f in result.files))
    return 0
