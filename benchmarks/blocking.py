"""How often the online supervisor halts, and how many halts each blocking answer resolves.

Prints the blocking table of docs/online.md:

1. the case study's full closed loop (window, N = 3, optimistic): every
   state reachable when any event of gamma(q) may fire; states with an empty
   gamma(q) before delivery are halts.  Each halt is also checked against the
   offline supervisor (18,715 states): is a delivery still possible at all?
   This column is not made of runs, so it is computed here.
2. random-choice runs of the case study (200 seeds), per option, and
3. random instances (200 with 3 and 200 with 4 robots on 6 x 8 warehouses,
   the package's seeded generator), smallest-label policy, per option:
   these columns come from the ``lookahead sweep`` commands in
   :data:`SWEEPS`, run into ``--out`` (resumable: a second call reads them).

Options: none; variable lookahead (grow to N = 4, 6); slack 2 paths;
decomposition; the banker's-test guard ``filter``; and ``rescue``.

Run from the repository root: ``python benchmarks/blocking.py [--quick] [--workers W]``.
"""

from __future__ import annotations

import argparse
import csv
import shlex
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lookahead_dsl import api, cli  # noqa: E402
from lookahead_dsl.online import OnlineSupervisor, closed_loop  # noqa: E402

# (row, closed-loop settings, the sweep flags of that row)
OPTIONS = [
    ("`window`, no option", {}, ("grow", "0")),
    ("`--grow 4`", {"grow": 4}, ("grow", "4")),
    ("`--grow 6`", {"grow": 6}, ("grow", "6")),
    ("`slack 2` paths", {"_slack": 2}, ("slack", "2")),
    ("`--decompose`", {"decompose": True}, ("decompose", "on")),
    ("`--guard filter`", {"guard": "filter"}, ("guard", "filter")),
    ("`--guard rescue`", {"guard": "rescue"}, ("guard", "rescue")),
]
CASE = "specs/paper_case_study.des --choice random --seeds {count}"
INSTANCES = "--instances {count} --robots 3,4"
# One sweep per option family and source; the table's rows pick their combination.
SWEEPS = {
    "case-grow": CASE + " --grow 0,4,6",
    "case-slack": CASE + " --slack 2",
    "case-decompose": CASE + " --decompose on",
    "case-guard": CASE + " --guard filter,rescue",
    "instances-grow": INSTANCES + " --grow 0,4,6",
    "instances-slack": INSTANCES + " --slack 2",
    "instances-decompose": INSTANCES + " --decompose on",
    "instances-guard": INSTANCES + " --guard filter,rescue",
}


def _supervisor(model, kw, **extra):
    kw = dict(kw)
    slack = kw.pop("_slack", 0)
    if slack:
        model = replace(model, lookahead=replace(model.lookahead, path="slack", slack=slack))
    return OnlineSupervisor(model, **kw, **extra)


def offline_states(model):
    """Cell tuples of the offline supervisor's states (where delivery is still possible)."""
    compiled = api.compile_warehouse(model)
    sup = compiled.supervisor
    rms = compiled.robots
    maps = [{lab: rm.cells[s] for s, lab in enumerate(rm.automaton.state_labels)} for rm in rms]
    out = set()
    for lab in sup.state_labels:
        plant_label = lab[0] if isinstance(lab, tuple) and isinstance(lab[0], tuple) else lab
        out.add(tuple(m[x] for m, x in zip(maps, plant_label)))
    return out, sup.num_states


def case_study_loop(model) -> dict[str, str]:
    """The closed-loop column: halting states of reachable states, per option."""
    print("== case study, full closed loop (window, N = 3, optimistic, every choice in gamma)")
    try:
        alive, size = offline_states(model)
        print(f"   offline supervisor: {size} states")
    except Exception as exc:  # the offline comparison is a bonus
        alive, size = None, None
        print(f"   (offline supervisor unavailable: {exc})")
    column = {}
    for label, kw, _ in OPTIONS + [("`horizon`, no option", {"reading": "horizon"}, None)]:
        t0 = time.perf_counter()
        sup = _supervisor(model, kw)
        seen, halts = closed_loop(sup)
        extra = ""
        if alive is not None and label.startswith("`window`"):
            spurious = sum(1 for q in halts if sup.cells(q) in alive)
            extra = f"; {spurious} of them still admit a delivery (inside the offline supervisor)"
        if alive is not None and label.startswith("`horizon`"):
            outside = sum(1 for q in halts if sup.cells(q) not in alive)
            extra = f"; {outside} of them outside the offline supervisor (true deadlocks)"
        print(
            f"   {label:22s} reachable {len(seen):6d}  halting states {len(halts):4d}{extra}"
            f"  ({time.perf_counter() - t0:.1f} s)"
        )
        column[label] = f"{len(halts):,} of {len(seen):,}" + (" reachable" if not column else "")
    return column


def sweep_columns(out: Path, count: int, workers: int | None) -> dict[str, dict[str, int]]:
    """Runs not delivered (delivered for the case study) per row, from the sweeps' summaries."""
    cells: dict[str, dict[str, int]] = {"case": {}, "3": {}, "4": {}}
    for name, flags in SWEEPS.items():
        argv = shlex.split(flags.format(count=count)) + ["-o", str(out / name)]
        argv += ["--workers", str(workers)] if workers else []
        print(f"\n$ lookahead sweep {' '.join(argv)}", flush=True)
        t0 = time.perf_counter()
        if cli.main(["sweep", *argv]) != 0:
            raise SystemExit(f"the sweep {name} failed")
        print(f"   ({time.perf_counter() - t0:.1f} s)")
        with open(out / name / "summary.csv", encoding="utf-8", newline="") as f:
            for row in csv.DictReader(f):
                label = _row_of(name, row)
                if name.startswith("case"):
                    cells["case"][label] = int(row["delivered"])
                else:
                    cells[row["robots"]][label] = int(row["runs"]) - int(row["delivered"])
    return cells


def _row_of(sweep: str, row: dict[str, str]) -> str:
    """The table row a summary row belongs to."""
    axis = sweep.split("-", 1)[1]
    value = {"grow": row["grow"], "slack": "2", "decompose": "on", "guard": row["guard"]}[axis]
    return next(label for label, _, flag in OPTIONS if flag == (axis, value))


def table(loop: dict[str, str], cells: dict[str, dict[str, int]], count: int) -> str:
    lines = [
        f"| | case study: halting states of the full closed loop (every choice in gamma) | case study: "
        f"random-choice runs delivered ({count} seeds) | random 3-robot instances blocked ({count}) | "
        f"random 4-robot instances blocked ({count}) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for label in [o[0] for o in OPTIONS] + ["`horizon`, no option"]:
        figures = [cells[c].get(label) for c in ("case", "3", "4")]
        shown = ["" if f is None else str(f) for f in figures]
        if label == "`--guard rescue`":
            shown = [f"**{x}**" if x else x for x in shown]
            lines.append(
                f"| {label} | **{loop[label].split(' of ')[0]}** of {loop[label].split(' of ')[1]} | "
                + " | ".join(shown)
                + " |"
            )
            continue
        lines.append(f"| {label} | {loop[label]} | " + " | ".join(shown) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="50 seeds and instances instead of 200")
    ap.add_argument("--workers", type=int, help="the sweeps' local workers (default: one per CPU)")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "blocking", help="the sweeps' folders")
    args = ap.parse_args()
    count = 50 if args.quick else 200
    model = api.load(str(ROOT / "specs" / "paper_case_study.des"))
    loop = case_study_loop(model)
    cells = sweep_columns(args.out / str(count), count, args.workers)
    print("\n" + table(loop, cells, count))


if __name__ == "__main__":
    main()
