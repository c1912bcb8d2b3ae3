"""``lookahead run FILE``: the online limited-lookahead supervisor, event by event.

Human output is one line per event and a summary; ``--json`` prints the run
(docs/online.md); ``--trace F`` writes the same JSON to F; ``--events F``
writes the typed event trace (JSON lines, one record per event with
periodic snapshots: the form for large fleets).  Exit 0 when
the robots are delivered or ``--steps`` stopped the run, 1 when it is
blocked (or the spec has errors), 2 on bad usage.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from ..semantics.options import ATTITUDES, CHOICES, GUARDS, READINGS
from . import _output
from .progress import ProgressBar

if TYPE_CHECKING:
    from .. import api
    from ..online import OnlineSupervisor, Run, Step
else:  # imported on first use: building the parser stays cheap
    from ._api import api


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser(
        "run",
        help="run the online limited-lookahead supervisor",
        description="Run the paper's online supervisor on a warehouse spec: at each state "
        "truncate every robot to N steps, synthesize SUP(q) and fire one enabled event.",
    )
    p.add_argument("file", metavar="FILE", help="a .des spec with a warehouse")
    p.add_argument("--json", action="store_true", help="print the run as JSON")
    p.add_argument("--no-timing", action="store_true", help="leave the times out (for golden traces)")
    p.add_argument("--trace", metavar="F", help="also write the run as JSON to F")
    p.add_argument("--events", metavar="F", help="also write the run as an event trace (JSON lines) to F")
    p.add_argument(
        "--lookahead",
        type=_output.positive_number("the lookahead"),
        metavar="N",
        help="lookahead N (default: the spec's)",
    )
    p.add_argument("--attitude", choices=ATTITUDES)
    p.add_argument("--reading", choices=READINGS)
    p.add_argument(
        "--at",
        metavar="CELLS",
        help="start with the robots at these cells: one entry "
        "per robot, a cell (0 waiting, 71 delivered) or cell:n, e.g. 7,4,1",
    )
    p.add_argument(
        "--steps", type=_output.positive_number("the number of steps", 0), metavar="K", help="stop after K events"
    )
    p.add_argument("--seed", type=int, metavar="S", help="seed of the random choice policy")
    p.add_argument("--choice", choices=CHOICES, help="which enabled event fires (default: the spec's)")
    p.add_argument(
        "--decompose",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="synthesize independent groups of robots alone (less halting)",
    )
    p.add_argument(
        "--grow",
        type=_output.positive_number("the lookahead bound", 0),
        metavar="M",
        help="variable lookahead: when nothing is enabled retry up to N = M",
    )
    p.add_argument(
        "--guard",
        choices=GUARDS,
        help="blocking answer: filter = never enter a state without a completion "
        "order (banker's test); rescue = also move the first robot of such an order "
        "when nothing else may move",
    )
    p.add_argument(
        "--admit",
        type=_output.positive_number("the number of robots admitted"),
        metavar="K",
        help="at most K robots on the grid at once; the others wait in the waiting area (default: the spec's)",
    )
    p.add_argument(
        "--budget",
        type=_output.positive_number("the budget"),
        metavar="STATES",
        help="the largest window product explored at one state (default: 2,000,000)",
    )
    p.set_defaults(func=run)


def _usage(message: str) -> int:
    return _output.usage_error("run", message)


def run(args: argparse.Namespace) -> int:
    model = api.load(args.file)
    if model.warehouse is None or not model.robots:
        return _usage(f"{args.file} has no warehouse with robots to run")
    overrides = dict(
        n=args.lookahead,
        attitude=args.attitude,
        reading=args.reading,
        choice=args.choice,
        decompose=args.decompose,
        grow=args.grow,
        guard=args.guard,
        admit=args.admit,
        budget=args.budget,
    )
    try:
        sup = api.OnlineSupervisor(model, seed=args.seed, **overrides)
        start = sup.state_at(args.at.split(",")) if args.at else None
        if start is not None:
            _no_shared_cell(sup, start)
    except ValueError as exc:
        return _usage(_placement_problems(args.at, exc) if args.at else str(exc))
    timing = not args.no_timing
    with ProgressBar(enabled=not args.json) as bar:
        printer = _EventPrinter(sup, timing, bar.say) if not args.json else None
        total = _moves_left(sup, start)
        seen: list = []

        def on_step(step: Step) -> None:
            bar.update("events", len(seen), total)  # moves made of the moves left at the start
            seen.append(step)
            if printer:
                printer.line(step)

        try:
            result = api.run_supervisor(sup, start, args.steps, on_step)
        except api.BudgetExceeded as exc:
            print(
                f"lookahead run: {exc}\nhelp: read the lookahead as a horizon (--reading horizon), "
                "synthesize groups alone (--decompose) or raise --budget",
                file=sys.stderr,
            )
            return 1
    from ..online.run import run_json_text  # the online stage loads only for `run`
    from ..online.trace import trace_text

    text = run_json_text(result.to_json(timing))
    if args.trace:
        Path(args.trace).write_text(text, encoding="utf-8")  # OSError: E901 from the dispatcher
    if args.events:
        digest = "sha256:" + hashlib.sha256(Path(args.file).read_bytes()).hexdigest()
        Path(args.events).write_text(trace_text(result.to_trace(digest, timing=timing)), encoding="utf-8")
    if args.json:
        sys.stdout.write(text)
    elif printer is not None:
        printer.summary(result)
    return 1 if result.outcome == "blocked" else 0


def _placement_problems(at: str, exc: ValueError) -> str:
    """``--at``'s problems: on one line, or one a line when there are several."""
    problems = getattr(exc, "problems", (str(exc),))
    if len(problems) == 1:
        return f"--at {at}: {problems[0]}"
    return f"--at {at}: {len(problems)} problems\n" + "\n".join(f"  {p}" for p in problems)


def _no_shared_cell(sup: OnlineSupervisor, state: tuple[int, ...]) -> None:
    """``ValueError`` when ``--at`` puts two robots in one cell they may not
    share, or more robots in a zone than it holds."""
    placed = list(zip(sup.robot_ids, sup.cells(state)))
    for k, (a, cell) in enumerate(placed):
        crowd = sup.mutex.crowds(a, cell, placed[:k])
        if not crowd:
            continue
        same = [b for b, other in placed[:k] if other == cell and b in crowd]
        if same:
            raise ValueError(f"robots {same[0]} and {a} are both at cell {cell}")
        ids = ", ".join(str(b) for b in crowd)
        raise ValueError(f"robots {ids} and {a} are in one zone at once, more than its capacity")


def _moves_left(sup: OnlineSupervisor, start: tuple[int, ...] | None) -> int:
    from ..online.policy import moves_to_marker

    state = start if start is not None else sup.initial_state()
    total = 0
    for rid, s in zip(sup.robot_ids, state):
        g = sup.robot_model(rid).automaton
        total += moves_to_marker(g.delta, g.marked)[s]
    return max(total, 1)


class _EventPrinter:
    """One line per decision, then the summary."""

    def __init__(self, sup: OnlineSupervisor, timing: bool, say: Callable[..., None] = print) -> None:
        self.sup = sup
        self.timing = timing
        self.say = say  # prints a line (with the progress bar out of its way)
        self.count = 0

    def line(self, step: Step) -> None:
        state = ",".join(map(str, step.state))
        enabled = " ".join(map(str, step.enabled)) or "-"
        if step.fired is None:
            fired = "nothing enabled"
        else:
            self.count += 1
            fired = f"fire {step.fired} ({_move(self.sup, step.fired)})"
        extra = f"  [{step.note}]" if step.note else ""
        for change in step.changes:
            self.say(f"      change: {change}")
        t = f"  {step.seconds * 1000:.2f} ms" if self.timing else ""
        num = f"{self.count:4d}" if step.fired is not None else "   -"
        self.say(
            f"{num}  ({state})  SUP {step.supervisor_states}  windows "
            f"{','.join(map(str, step.window_states))}  enabled {enabled}  {fired}{t}{extra}"
        )

    def summary(self, result: Run) -> None:
        state = ",".join(map(str, result.final_state))
        if result.outcome == "delivered":
            head = f"delivered: every robot reached the delivery in {result.events_fired} events"
        elif result.outcome == "stopped":
            head = f"stopped after {result.events_fired} events at ({state})"
        else:
            head = f"blocked at ({state}) after {result.events_fired} events: {result.reason}"
        print(head)
        print(f"largest SUP(q): {result.max_supervisor_states} states")
        if self.timing:
            med, mx = result.step_seconds()
            print(
                f"per-step time: median {med * 1000:.3f} ms, max {mx * 1000:.3f} ms over {len(result.steps)} decisions"
            )


def _move(sup: OnlineSupervisor, label: int) -> str:
    rid = sup.robot_of(label)
    if rid is None:
        return "?"
    direction = getattr(sup.robot_model(rid), "direction", {}).get(label, "?")
    return f"robot {rid} {direction}"
