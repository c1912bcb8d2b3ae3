"""``lookahead check FILE...``: parse and check specs, report every problem.

Beyond the language checks, a warehouse spec's robot models are built (as
``lookahead run`` would build them, under the spec's path policy), so a task
whose paths cannot be laid out (E452) shows here too; and the compositions
of plain automata are evaluated (up to a budget), so what ``supcon`` finds
suspicious in its inputs (W007, W008) shows before a synthesis.
"""

from __future__ import annotations

import sys

from ..api import BudgetExceeded, check, evaluate, robot_model
from ..diagnostics import Diagnostic, DiagnosticError, summary
from . import _output
from .progress import ProgressBar


def register(subparsers) -> None:
    p = subparsers.add_parser("check", help="check .des files and report every problem")
    p.add_argument("files", nargs="+", metavar="FILE", help=".des files to check")
    p.set_defaults(func=run)


def run(args) -> int:
    status = 0
    with ProgressBar() as bar:
        for path in args.files:
            status = max(status, _check_one(path, bar))
    return status


def _check_one(path: str, bar: ProgressBar) -> int:
    """Check one file, print what it found; 1 when it has errors."""
    bar.update(f"checking {path}")
    model, diagnostics = check(path)
    if model is not None:
        path_errors = robot_model_errors(model, bar)
        if path_errors:
            model, diagnostics = None, sorted(diagnostics + path_errors, key=Diagnostic.sort_key)
    if model is not None and model.compositions:
        bar.update("compositions")
        found = composition_diagnostics(model)
        diagnostics = sorted(diagnostics + found, key=Diagnostic.sort_key)
        if any(d.severity == "error" for d in found):
            model = None
    _print(diagnostics, bar)
    if model is None:
        bar.say(f"{path}: {summary(diagnostics)}", sys.stderr)
        return 1
    warnings = f", {summary(diagnostics)}" if diagnostics else ""
    bar.say(f"{path}: ok ({describe(model)}){warnings}")
    return 0


def robot_model_errors(model, bar: ProgressBar | None = None) -> list[Diagnostic]:
    """What building each robot's model reports (E452), robot by robot."""
    if model.warehouse is None:
        return []
    found: list[Diagnostic] = []
    robots = sorted(model.robots, key=lambda r: r.id)
    for k, robot in enumerate(robots):
        if bar is not None:
            bar.update("robot models", k, len(robots))
        try:
            robot_model(model, robot)
        except DiagnosticError as exc:
            found.extend(exc.diagnostics)
    return found


CHECK_BUDGET = 200_000  # products a check evaluates; a larger one is left to synth


def composition_diagnostics(model) -> list[Diagnostic]:
    """What evaluating the compositions reports: supcon's warnings, and
    errors such as an event controllable in one operand and not in another."""
    found: list[Diagnostic] = []
    try:
        evaluate(model, found, budget=CHECK_BUDGET)
    except BudgetExceeded:
        pass  # the warnings met before the large product stay
    except DiagnosticError as exc:
        found += exc.diagnostics
    return found


def _print(diagnostics: list[Diagnostic], bar: ProgressBar) -> None:
    for d in diagnostics:
        source = _output.source_of(d.span.file) if d.span else None
        bar.say(d.render(source), sys.stderr)


def describe(model) -> str:
    """What a file holds, in a few words: ``3 robots, 7x10 grid``."""
    parts = []
    if model.robots:
        parts.append(_count(len(model.robots), "robot"))
    if model.warehouse is not None:
        parts.append(f"{model.warehouse.rows}x{model.warehouse.cols} grid")
    if model.changes:
        parts.append(_count(len(model.changes), "change"))
    if model.automata:
        parts.append(_count(len(model.automata), "automaton", "automata"))
    if model.compositions:
        parts.append(_count(len(model.compositions), "composition"))
    return ", ".join(parts) or "empty"


def _count(n: int, word: str, plural: str | None = None) -> str:
    return f"{n} {word if n == 1 else plural or word + 's'}"
