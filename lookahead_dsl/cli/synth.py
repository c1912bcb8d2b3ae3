"""``lookahead synth FILE [--json]``: sizes of the robots, plant, spec and
offline supervisor (warehouse specs) or of every named automaton (generic
specs), with the time each took."""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING, Any

from ..automata.automaton import Automaton
from ..diagnostics import Diagnostic
from ..semantics.model import Model
from ..warehouse.plant import DEFAULT_BUDGET
from . import _output
from .progress import ProgressBar

if TYPE_CHECKING:
    from .. import api
    from ..warehouse.plant import Compiled
else:  # imported on first use: building the parser stays cheap
    from ._api import api


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser(
        "synth",
        help="build the automata and the offline supervisor, and report their sizes",
        description="Build the robot models, the plant, the mutual-exclusion spec and the "
        "offline supervisor (or every named automaton of a generic spec) and report sizes.",
    )
    p.add_argument("file", metavar="FILE", help="a .des spec")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    add_budget(p)
    p.add_argument("--no-timing", action="store_true", help="leave the times out")
    p.set_defaults(func=run)


_positive = _output.positive_number("the budget")


def add_budget(p: argparse.ArgumentParser) -> None:
    """The ``--budget N`` option of build and synth."""
    p.add_argument(
        "--budget",
        type=_positive,
        default=DEFAULT_BUDGET,
        metavar="N",
        help=f"skip a plant or supervisor above N states (default {DEFAULT_BUDGET:,})",
    )


def _size(g: Automaton | None) -> dict[str, int] | None:
    return None if g is None else {"states": g.num_states, "transitions": g.num_transitions}


STAGES = ("plant", "spec", "supervisor")


def synth_report(
    model: Model, budget: int, *, bar: ProgressBar | None = None, rows: Rows | None = None
) -> tuple[dict[str, Any], list[Diagnostic]]:
    """The report as JSON-ready data, and the warnings met on the way;
    ``rows`` prints each stage's line as it finishes."""
    data: dict[str, Any] = {}
    warnings: list[Diagnostic] = []
    seconds: dict[str, float] = {}
    if model.warehouse is not None and model.robots:
        compiled = api.compile_warehouse(
            model, budget, progress=bar.tick if bar else None, finished=rows.finished if rows else None
        )
        data["robots"] = {str(rm.robot): _size(rm.automaton) for rm in compiled.robots}
        for stage in STAGES:
            data[stage] = _size(getattr(compiled, stage))
        warnings += compiled.diagnostics
        seconds.update(compiled.seconds)
        if rows:
            rows.skipped(data)
    if model.automata or model.compositions:
        clock = time.perf_counter()
        if bar:
            bar.update("automata")
        named = evaluate_named(model, warnings)
        data["automata"] = {name: _size(g) for name, g in named.items()}
        seconds["automata"] = time.perf_counter() - clock
        if rows:
            rows.automata(data["automata"], seconds["automata"])
    if warnings:
        data["warnings"] = [d.message for d in warnings]
    data["seconds"] = {k: round(v, 4) for k, v in seconds.items()}
    return data, warnings


def evaluate_named(model: Model, warnings: list[Diagnostic] | None = None) -> dict[str, Any]:
    """Every named automaton of a generic spec (the language's evaluator);
    ``warnings`` collects what supcon finds suspicious in its inputs."""
    return dict(api.evaluate(model, warnings))


def run(args: argparse.Namespace) -> int:
    model = api.load(args.file)
    with ProgressBar(enabled=not args.json) as bar:
        rows = None if args.json else Rows(model, bar, timing=not args.no_timing)
        data, warnings = synth_report(model, args.budget, bar=bar, rows=rows)
    if args.no_timing:
        data.pop("seconds", None)
    if warnings:
        _output.print_diagnostics(warnings)
    if args.json:
        _output.print_json(data)
    return 0


class Rows:
    """The human report, a line per automaton printed as its stage finishes
    (names aligned over every line the report can have)."""

    def __init__(self, model: Model, bar: ProgressBar, timing: bool = True):
        self.bar = bar
        self.timing = timing
        names = [d.name for d in model.automata] + [c.name for c in model.compositions]
        if model.warehouse is not None and model.robots:
            names += [f"robot {r.id}" for r in model.robots] + list(STAGES)
        self.width = max((len(n) for n in names), default=0)
        self.printed: set[str] = set()

    def finished(self, stage: str, compiled: Compiled) -> None:
        """``compile_warehouse``'s ``finished``: print the stage's lines."""
        if stage == "robots":
            for rm in compiled.robots:
                self.row(f"robot {rm.robot}", _size(rm.automaton))
            self.say(f"{'robots':<{self.width}}  built in {compiled.seconds['robots']:.3f} s", "robots")
        else:
            self.row(stage, _size(getattr(compiled, stage)), compiled.seconds.get(stage))
        self.printed.add(stage)

    def skipped(self, data: dict[str, Any]) -> None:
        """The stages over the budget, after the ones built."""
        for stage in STAGES:
            if stage not in self.printed:
                self.row(stage, data[stage])

    def automata(self, sizes: dict[str, Any], secs: float) -> None:
        for name, size in sizes.items():
            self.row(name, size)
        self.say(f"automata evaluated in {secs:.3f} s", "automata")

    def row(self, name: str, size: dict | None, secs: float | None = None) -> None:
        self.bar.say(report_line(name, size, secs if self.timing else None, self.width))

    def say(self, text: str, what: str) -> None:
        if self.timing:
            self.bar.say(text)


def report_line(name: str, size: dict | None, secs: float | None, width: int) -> str:
    """One automaton's line: name, states, transitions and the stage's time."""
    if size is None:
        return f"{name:<{width}}  skipped (over the state budget)"
    text = f"{name:<{width}}  {size['states']:>9,} states  {size['transitions']:>9,} transitions"
    if secs is not None:
        text += f"  {secs:7.3f} s"
    return text
