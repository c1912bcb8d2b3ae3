"""A whole sweep: sources, the runs left to do, the cluster, the files.

:func:`load_sources` reads the specs (parsed and checked here, once) and
draws the random instances; :func:`run_sweep` runs what the folder does not
hold yet and writes results.csv, summary.csv and the plots.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from ..semantics import load
from ..warehouse.instances import instance, instance_name
from .cluster import client, run_jobs
from .plan import Source, SweepArgs, keep_robots, runs, with_slack
from .plots import write_plots
from .store import ResultStore, write_atomic
from .summary import summary_text

__all__ = ["SweepResult", "load_sources", "run_sweep"]

Progress = Callable[[str, int, int], None]  # (stage, done, total)


@dataclass(frozen=True)
class SweepResult:
    folder: Path
    runs: int  # rows in results.csv
    ran: int  # runs done by this call (the others were in the folder already)
    outcomes: dict[str, int]
    files: tuple[Path, ...]


def load_sources(args: SweepArgs) -> list[Source]:
    """Every model the sweep runs, in results.csv order; ``ValueError`` for a
    spec without a warehouse and robots, or with fewer robots than asked;
    ``DiagnosticError`` for a spec with errors."""
    out = []
    for path in args.specs:
        model = load(path)
        if model.warehouse is None or not model.robots:
            raise ValueError(f"{path} has no warehouse with robots to run")
        for slack in args.slack if args.slack is not None else (None,):
            variant = model if slack is None else with_slack(model, slack)
            label = path + _variant(slack)
            for n in args.robots or (len(model.robots),):
                out.append(Source(label, label, keep_robots(variant, n)))
    return out + _instances(args)


def _instances(args: SweepArgs) -> list[Source]:
    """The random instances: for each robot count and path variant, ``args.instances`` of them."""
    if not args.instances:
        return []
    if not args.robots:
        raise ValueError("--instances needs --robots (how many robots each instance has)")
    rows, cols = args.grid
    out = []
    for n in args.robots:
        for slack in args.slack if args.slack is not None else (None,):
            for i in range(args.instances):
                model = instance(i, n, rows, cols)
                model = model if slack is None else with_slack(model, slack)
                out.append(
                    Source(
                        instance_name(n, rows, cols, i) + _variant(slack),
                        instance_name(n, rows, cols) + _variant(slack),
                        model,
                    )
                )
    return out


def _variant(slack: int | None) -> str:
    """How a path variant shows in the spec column (nothing without --slack)."""
    if slack is None:
        return ""
    return f" slack {slack}" if slack else " shortest"


def run_sweep(
    args: SweepArgs,
    sources: list[Source],
    folder: Path,
    workers: int = 1,
    scheduler: str | None = None,
    progress: Progress | None = None,
) -> SweepResult:
    """Run the sweep's missing runs and write its files (``SweepRefused`` when
    ``folder`` holds another sweep)."""
    args = replace(args, models=tuple(s.digest for s in sources))
    jobs = list(runs(args, sources))
    with ResultStore(folder, args) as store:
        todo = [j for j in jobs if j.key not in store.done]
        total, done = len(jobs), len(jobs) - len(todo)
        report = progress or (lambda stage, done, total: None)
        report("starting the cluster" if todo else "runs", done, total)

        def on_row(row: dict[str, str]) -> None:
            nonlocal done
            store.append(row)
            done += 1
            report("runs", done, total)

        if todo:
            with client(workers, scheduler) as c:
                report("runs", done, total)
                run_jobs(c, sources, todo, on_row)
                report("closing the cluster", done, total)
        rows = store.finish(j.key for j in jobs)
    report("plots", done, total)
    family = {s.spec: s.family for s in sources}
    write_atomic(folder / "summary.csv", summary_text(rows, family))
    files = [folder / "results.csv", folder / "summary.csv", *write_plots(rows, family, folder)]
    outcomes: dict[str, int] = {}
    for r in rows:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
    return SweepResult(folder, len(rows), len(todo), outcomes, tuple(files))
