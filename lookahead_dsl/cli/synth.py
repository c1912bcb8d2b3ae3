"""``lookahead synth FILE [--json]``: sizes of the robots, plant, spec and
offline supervisor (warehouse specs) or of every named automaton (generic
specs), with the time each took."""

from __future__ import annotations

import time
from typing import Any

from .. import api
from ..diagnostics import Diagnostic
from ..semantics.model import Model
from . import _output
from .progress import ProgressBar


def register(subparsers) -> None:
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


def add_budget(p) -> None:
    """The ``--budget N`` option of build and synth."""
    p.add_argument("--budget", type=_positive, default=api.DEFAULT_BUDGET, metavar="N",
                   help=f"skip a plant or supervisor above N states (default {api.DEFAULT_BUDGET:,})")


def _size(g) -> dict[str, int] | None:
    return None if g is None else {"states": g.num_states, "transitions": g.num_transitions}


def synth_report(model: Model, budget: int, *, bar: ProgressBar | None = None) -> tuple[dict[str, Any], list[Diagnostic]]:
    """The report as JSON-ready data, and the warnings met on the way."""
    data: dict[str, Any] = {}
    warnings: list[Diagnostic] = []
    seconds: dict[str, float] = {}
    progress = bar.update if bar is not None else None
    if model.warehouse is not None and model.robots:
        compiled = api.compile_warehouse(model, budget, progress=progress)
        data["robots"] = {str(rm.robot): _size(rm.automaton) for rm in compiled.robots}
        data["plant"] = _size(compiled.plant)
        data["spec"] = _size(compiled.spec)
        data["supervisor"] = _size(compiled.supervisor)
        warnings += compiled.diagnostics
        seconds.update(compiled.seconds)
    if model.automata or model.compositions:
        clock = time.perf_counter()
        if progress:
            progress("automata", 0, 1)
        named = evaluate_named(model, warnings)
        data["automata"] = {name: _size(g) for name, g in named.items()}
        seconds["automata"] = time.perf_counter() - clock
    if warnings:
        data["warnings"] = [d.message for d in warnings]
    data["seconds"] = {k: round(v, 4) for k, v in seconds.items()}
    return data, warnings


def evaluate_named(model: Model, warnings: list[Diagnostic] | None = None) -> dict[str, Any]:
    """Every named automaton of a generic spec (the language's evaluator);
    ``warnings`` collects what supcon finds suspicious in its inputs."""
    return dict(api.evaluate(model, warnings))


def run(args) -> int:
    model = api.load(args.file)
    with ProgressBar(enabled=not args.json) as bar:
        data, warnings = synth_report(model, args.budget, bar=bar)
    if args.no_timing:
        data.pop("seconds", None)
    if warnings:
        _output.print_diagnostics(warnings)
    if args.json:
        _output.print_json(data)
    else:
        print(human_report(data))
    return 0


def human_report(data: dict[str, Any]) -> str:
    """The report as aligned text lines."""
    seconds = data.get("seconds", {})
    rows: list[tuple[str, dict | None, float | None]] = []
    for rid, size in data.get("robots", {}).items():
        rows.append((f"robot {rid}", size, None))
    for key, name in (("plant", "plant"), ("spec", "spec"), ("supervisor", "supervisor")):
        if key in data:
            rows.append((name, data[key], seconds.get(key)))
    for name, size in data.get("automata", {}).items():
        rows.append((name, size, None))
    width = max((len(r[0]) for r in rows), default=0)
    lines = []
    for name, size, secs in rows:
        if size is None:
            lines.append(f"{name:<{width}}  skipped (over the state budget)")
            continue
        text = f"{name:<{width}}  {size['states']:>9,} states  {size['transitions']:>9,} transitions"
        if secs is not None:
            text += f"  {secs:7.3f} s"
        lines.append(text)
    if "robots" in seconds:
        lines.append(f"{'robots':<{width}}  built in {seconds['robots']:.3f} s")
    if "automata" in seconds:
        lines.append(f"automata evaluated in {seconds['automata']:.3f} s")
    return "\n".join(lines)
