"""``lookahead render FILE [NAME | --grid | --replay TRACE] -o OUT``.

- ``NAME``: draw one automaton through Graphviz: ``ROBOT1`` .. ``ROBOTn``
  (cells as state labels, moves as N/E/S/W), ``PLANT``, ``SPEC``, ``SUPER``,
  or any named automaton of a generic spec.
- ``--grid``: the warehouse with each robot's start, item, goal and path
  region in its own colour (the paper's Fig. 6; ``--robots 1`` draws one
  robot as in Fig. 4, ``--robots none`` the bare grid of Fig. 3).
- ``--replay [TRACE]``: a run animated over the grid, .svg or .html (a trace from
  ``lookahead run --trace`` or ``--events``, or a fresh run; see
  :mod:`lookahead_dsl.export.replay` and :func:`_replay`); on a grid too large
  for numbered cells, the canvas page of :mod:`lookahead_dsl.export.replay_fleet`
  (.html only).

The picture format comes from OUT's suffix: .svg, .png or .pdf.  An
automaton's states and events show their numbers, names or both
(``--labels``; numbers match TCT's ``condat``: "disable at 6: 11"), laid out
left to right or top to bottom (``--layout``, for wide products).
"""

from __future__ import annotations

import argparse
import sys
from difflib import get_close_matches
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..export.dot import LABELS, RANKDIR
from ..semantics.model import Model
from . import _output
from .synth import evaluate_named

if TYPE_CHECKING:
    from .. import api
    from ..warehouse.robots import RobotModel
else:  # imported on first use: building the parser stays cheap
    from ._api import api

# Drawing more states than this takes Graphviz minutes and shows nothing.
MAX_STATES = 2000


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser(
        "render",
        help="draw an automaton or the warehouse grid (svg, png, pdf)",
        description="Draw one automaton of the spec, the warehouse grid, or a replay.",
    )
    p.add_argument("file", metavar="FILE", help="a .des spec")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("name", nargs="?", metavar="NAME", help="ROBOT1, PLANT, SPEC, SUPER or an automaton's name")
    what.add_argument("--grid", action="store_true", help="draw the warehouse with the robots' tasks")
    what.add_argument(
        "--replay",
        metavar="TRACE",
        nargs="?",
        const="",
        help="animate a run over the grid (.svg or .html): the trace from "
        "lookahead run --trace or --events, or without TRACE a fresh run with the spec's "
        "settings",
    )
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="OUT.svg, OUT.png or OUT.pdf")
    p.add_argument(
        "--robots",
        metavar="LIST",
        default=None,
        help="with --grid: only these robots, e.g. 1 (the paper's Fig. 4) or none (Fig. 3)",
    )
    p.add_argument(
        "--max-states",
        type=_output.positive_number("the number of states"),
        default=MAX_STATES,
        metavar="N",
        help=f"refuse to draw more than N states (default {MAX_STATES})",
    )
    p.add_argument(
        "--labels",
        choices=LABELS,
        default=None,
        help="with NAME: what states and events show (default both; a robot's moves by name); "
        "number matches the states and events of tct condat",
    )
    p.add_argument(
        "--layout",
        choices=tuple(RANKDIR),
        default=None,
        help="with NAME: the direction of the drawing (top-bottom suits wide products)",
    )
    p.set_defaults(func=run)


def _usage(message: str) -> int:
    return _output.usage_error("render", message)


def run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    fmt = out.suffix.lstrip(".").lower()
    if args.name is None and (args.labels or args.layout):
        return _usage("--labels and --layout draw an automaton (NAME), not --grid or --replay")
    if args.replay is not None and fmt in ("svg", "html"):
        return _replay(api.load(args.file), args, fmt)
    if fmt not in ("svg", "png", "pdf"):
        return _usage(f"cannot tell the picture format from {args.output!r} (use .svg, .png or .pdf)")
    model = api.load(args.file)
    try:
        return _draw(model, args, out, fmt)
    except api.RenderError as exc:
        print(f"lookahead render: error: {exc}", file=sys.stderr)
        return 1


def _draw(model: Model, args: argparse.Namespace, out: Path, fmt: str) -> int:
    if args.replay is not None:
        return _usage("a replay is drawn as .svg or .html")
    if args.grid:
        if model.warehouse is None:
            return _usage(f"{args.file} has no warehouse to draw")
        robots = _chosen_robots(api.robot_models(model), args.robots)
        if isinstance(robots, str):
            return _usage(robots)
        picture = api.render_grid(model, robots, fmt)
    else:
        target = _find(model, args.name)
        if isinstance(target, str):
            return _usage(target)
        states = target.automaton.num_states if isinstance(target, api.RobotModel) else target.num_states
        if states > args.max_states:
            print(
                f"lookahead render: {args.name} has {states:,} states, more than "
                f"--max-states {args.max_states:,}: not drawn",
                file=sys.stderr,
            )
            return 1
        picture = api.render_automaton(target, fmt, labels=args.labels, layout=args.layout or "left-right")
    out.write_bytes(picture)  # OSError: E901 (cli/__init__.py)
    return 0


def _chosen_robots(robots: list[RobotModel], wanted: str | None) -> list[RobotModel] | str:
    """The robot models ``--robots`` names (all when not given), or an error."""
    if wanted is None:
        return robots
    if wanted.strip().lower() == "none":
        return []
    try:
        ids = {int(x) for x in wanted.replace(",", " ").split()}
    except ValueError:
        return f"--robots takes robot numbers or `none`, not {wanted!r}"
    known = {rm.robot for rm in robots}
    if ids - known:
        missing = ", ".join(map(str, sorted(ids - known)))
        return f"no robot {missing} (robots are {', '.join(map(str, sorted(known)))})"
    return [rm for rm in robots if rm.robot in ids]


def _find(model: Model, name: str) -> Any:
    """The robot model or automaton called ``name``, or an error message."""
    known: dict[str, object] = {}
    robots = api.robot_models(model) if model.warehouse is not None else []
    for rm in robots:
        known[rm.automaton.name] = rm
    key = name.upper()
    if key in known:
        return known[key]
    if robots and key in ("PLANT", "SPEC", "SUPER"):
        compiled = api.compile_warehouse(model, robots=robots)
        g = compiled.automata().get(key)
        return g if g is not None else f"{key} is over the state budget"
    if model.automata or model.compositions:
        named = evaluate_named(model)
        if name in named:
            return named[name]
        known.update(named)
    choices = sorted(known) + (["PLANT", "SPEC", "SUPER"] if robots else [])
    close = get_close_matches(name, choices, n=1)
    hint = f"; did you mean {close[0]}?" if close else ""
    return f"no automaton named {name!r} (known: {', '.join(choices) or 'none'}){hint}"


def _replay(model: Model, args: argparse.Namespace, fmt: str) -> int:
    """Animate a run's trace over the grid (a fresh run when no TRACE is given).

    A trace file is read as untrusted input: a file that is not a trace of
    this spec's runs is a positioned diagnostic (E901, E911-E914), exit 1.
    """
    from ..export.replay_fleet import is_fleet_size  # with the online stage: for replays only

    if model.warehouse is None or not model.robots:
        return _usage(f"{args.file} has no warehouse with robots to replay")
    if is_fleet_size(model.warehouse) and fmt != "html":
        return _usage(f"a grid of {model.warehouse.rows} x {model.warehouse.cols} cells is replayed as .html")
    if args.replay:
        trace = api.read_trace(args.replay, model)
    else:
        trace = api.run(model).to_trace(timing=False)
    if is_fleet_size(model.warehouse):
        picture = api.render_replay(model, [], trace, fmt)  # the canvas page needs no robot models
    else:
        picture = api.render_replay(model, api.robot_models(model), trace, fmt)
    Path(args.output).write_bytes(picture)  # OSError: E901 (cli/__init__.py)
    return 0
