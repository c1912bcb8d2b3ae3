"""Wall time of a sweep: one process in a plain loop against a local Dask cluster.

The sweep is the case study's blocking sweep of docs/online.md (200 seeds
of the random choice, ``--grow 0,4,6``: 600 runs).  Each way runs it from a
fresh process into a fresh folder, start-up and the files at the end
included:

- ``serial``: this script in ``--serial`` mode, the sweep's own worker
  function (``lookahead_dsl.sweep.task.execute``) called run after run in
  one process, no Dask;
- ``workers W`` for each W of ``--workers`` (default 2):
  ``lookahead sweep ... --workers W``.

The ways take turns in each round (the machine's speed drifts), the median
of ``--repeat`` rounds is printed with each way's ratio to serial, and the
rows of every way are checked to be the same (timing columns aside).

    python benchmarks/sweep.py [--seeds 200] [--repeat 3] [--workers 1,2]
"""

from __future__ import annotations

import argparse
import csv
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

SPEC = "specs/paper_case_study.des"


def sweep_flags(seeds: int) -> list[str]:
    return [SPEC, "--choice", "random", "--seeds", str(seeds), "--grow", "0,4,6"]


def serial(seeds: int, folder: Path) -> None:
    """The sweep's runs in this process, one after another, into ``folder``/results.csv."""
    from lookahead_dsl.sweep import COLUMNS, SweepArgs, load_sources
    from lookahead_dsl.sweep.plan import runs
    from lookahead_dsl.sweep.task import execute

    args = SweepArgs(specs=(SPEC,), choice=("random",), seeds=seeds, grow=(0, 4, 6))
    sources = load_sources(args)
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "results.csv", "w", encoding="utf-8", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(COLUMNS)
        for job in runs(args, sources):
            row = execute(sources[job.source].model, sources[job.source].digest, job)
            out.writerow([row[c] for c in COLUMNS])


def command(way: str, seeds: int, folder: Path) -> list[str]:
    if way == "serial":
        return [sys.executable, __file__, "--serial", str(folder), "--seeds", str(seeds)]
    workers = way.split()[1]
    return [
        sys.executable,
        "-m",
        "lookahead_dsl",
        "sweep",
        *sweep_flags(seeds),
        "--workers",
        workers,
        "-o",
        str(folder),
    ]


def untimed_rows(folder: Path) -> list[tuple[str, ...]]:
    from lookahead_dsl.sweep import COLUMNS, TIMING

    keep = [k for k, c in enumerate(COLUMNS) if c not in TIMING]
    with open(folder / "results.csv", encoding="utf-8", newline="") as f:
        return sorted(tuple(r[k] for k in keep) for r in list(csv.reader(f))[1:])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--workers", default="2", help="the local clusters' sizes, e.g. 1,2")
    ap.add_argument("--serial", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.serial is not None:
        serial(args.seeds, args.serial)
        return
    ways = ("serial", *(f"workers {int(w)}" for w in args.workers.split(",")))
    times: dict[str, list[float]] = {w: [] for w in ways}
    rows: dict[str, list[tuple[str, ...]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            for way in ways:
                folder = Path(tmp) / f"{way.replace(' ', '')}-{k}"
                t0 = time.perf_counter()
                subprocess.run(command(way, args.seeds, folder), cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
                times[way].append(time.perf_counter() - t0)
                rows[way] = untimed_rows(folder)
                print(f"   round {k + 1}: {way:9s} {times[way][-1]:7.1f} s", flush=True)
    same = all(rows[w] == rows["serial"] for w in ways)
    runs = len(rows["serial"])
    print(f"\n== {runs} runs ({' '.join(sweep_flags(args.seeds))}), median of {args.repeat} rounds")
    base = statistics.median(times["serial"])
    for way in ways:
        med = statistics.median(times[way])
        print(
            f"   {way:9s} {med:7.1f} s  (min {min(times[way]):.1f}, max {max(times[way]):.1f})  "
            f"serial / this: {base / med:.2f}"
        )
    print(f"   the same rows every way (timing columns aside): {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
