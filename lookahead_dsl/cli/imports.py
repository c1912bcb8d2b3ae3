"""``lookahead import movingai MAP SCEN [--robots N] [--crop X0,Y0,X1,Y1] [--lanes]
[-o FILE.des]``: a ``.des`` spec from a MovingAI map and scenario
(docs/movingai.md); printed, or written to FILE.des."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from . import _output

if TYPE_CHECKING:
    from ..importers import Crop


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser(
        "import",
        help="write a .des spec from another format (MovingAI benchmarks)",
        description="Write a .des spec from the files of another tool.",
    )
    formats = p.add_subparsers(dest="format", metavar="FORMAT")
    m = formats.add_parser(
        "movingai",
        help="a MovingAI .map and .scen (MAPF benchmarks)",
        description="A warehouse spec from a MovingAI grid map and scenario: cells numbered "
        "row by row from 1, obstacles as blocked cells, one robot per scenario line with a "
        "task from its start to its goal (no item), the mutex rule and a lookahead line.",
    )
    m.add_argument("map", metavar="MAP", help="the .map file")
    m.add_argument("scen", metavar="SCEN", help="the .scen file")
    m.add_argument(
        "--robots", type=_output.positive_number("--robots"), metavar="N", help="the first N agents (default: all)"
    )
    m.add_argument(
        "--crop",
        type=_crop,
        metavar="X0,Y0,X1,Y1",
        help="keep this rectangle (corners included, x the column, y the row from 0) "
        "and the agents whose start and goal lie in it",
    )
    m.add_argument(
        "--lanes",
        action="store_true",
        help="make every corridor one cell wide a one-way lane, directions alternating (robots never meet "
        "head on in it)",
    )
    m.add_argument("-o", "--output", metavar="FILE.des", help="write here (default: print)")
    m.set_defaults(func=run)
    p.set_defaults(func=lambda args: _output.usage_error("import", "say which format: movingai"))


def _crop(text: str) -> Crop:
    from ..importers import Crop

    parts = text.split(",")
    if len(parts) != 4 or not all(p.strip().isdigit() for p in parts):
        raise argparse.ArgumentTypeError(f"a crop is X0,Y0,X1,Y1 (four whole numbers), not {text!r}")
    return Crop(*(int(p) for p in parts))


def run(args: argparse.Namespace) -> int:
    from .. import api  # lazily

    grid = api.read_movingai_map(args.map)
    agents = api.read_movingai_scenario(args.scen, grid)
    try:
        done = api.movingai_model(
            grid, agents, robots=args.robots, crop=args.crop, scenario=args.scen, file=args.output, lanes=args.lanes
        )
    except api.ImportOptionError as exc:
        return _output.usage_error("import movingai", str(exc))
    text = api.movingai_spec(done)
    if args.output is None:
        sys.stdout.write(text)
        return 0
    Path(args.output).write_text(text, encoding="utf-8", newline="\n")
    w = done.model.warehouse
    assert w is not None, "an import always has a warehouse"
    print(
        f"{args.output}: {len(done.model.robots):,} robots on a {w.rows} x {w.cols} grid "
        f"({len(w.free_cells()):,} free cells)",
        file=sys.stderr,
    )
    return 0
