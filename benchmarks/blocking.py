"""How often the online supervisor halts, and how many halts each blocking answer resolves.

1. The case study's full closed loop (window, N = 3, optimistic): every
   state reachable when any event of gamma(q) may fire; states with an empty
   gamma(q) before delivery are halts.  Each halt is also checked against the
   offline supervisor (18,715 states): is a delivery still possible at all?
2. Random-choice runs of the case study (seeded), per option.
3. Random instances (3 and 4 robots on 6 x 8 warehouses), smallest-label
   policy, per option.

Options: none; variable lookahead (grow to N = 4, 6); slack 1 paths;
decomposition; the banker's-test guard ``filter``; and ``rescue``.

Run from the repository root: ``python benchmarks/blocking.py [--quick]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lookahead_dsl import api  # noqa: E402
from lookahead_dsl.online import OnlineSupervisor, closed_loop, run_supervisor  # noqa: E402

from tests.online_instances import some_model  # noqa: E402

OPTIONS = [
    ("none", {}),
    ("grow to N=4", {"grow": 4}),
    ("grow to N=6", {"grow": 6}),
    ("slack 2 paths", {"_slack": 2}),
    ("decompose", {"decompose": True}),
    ("guard filter", {"guard": "filter"}),
    ("guard rescue", {"guard": "rescue"}),
]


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


def case_study_loop(model) -> None:
    print("== case study, full closed loop (window, N = 3, optimistic, every choice in gamma)")
    try:
        alive, size = offline_states(model)
        print(f"   offline supervisor: {size} states")
    except Exception as exc:  # the offline comparison is a bonus
        alive, size = None, None
        print(f"   (offline supervisor unavailable: {exc})")
    for label, kw in OPTIONS:
        t0 = time.perf_counter()
        sup = _supervisor(model, kw)
        seen, halts = closed_loop(sup)
        reach = len(seen)
        dead = ""
        if alive is not None and label == "none":
            spurious = sum(1 for q in halts if sup.cells(q) in alive)
            dead = f"; {spurious} of them still admit a delivery (inside the offline supervisor)"
        print(f"   {label:14s} reachable {reach:6d}  halting states {len(halts):4d}{dead}"
              f"  ({time.perf_counter() - t0:.1f} s)")
    for reading in ("horizon",):
        sup = OnlineSupervisor(model, reading=reading)
        seen, halts = closed_loop(sup)
        reach = len(seen)
        extra = ""
        if alive is not None:
            outside = sum(1 for q in halts if sup.cells(q) not in alive)
            extra = f"; {outside} of them outside the offline supervisor (true deadlocks)"
        print(f"   {reading:14s} reachable {reach:6d}  halting states {len(halts):4d}{extra}")


def random_runs(model, seeds: int) -> None:
    print(f"\n== case study, random-choice runs ({seeds} seeds): delivered / blocked")
    for label, kw in OPTIONS:
        done = 0
        for seed in range(seeds):
            run = run_supervisor(_supervisor(model, kw, choice="random", seed=seed))
            done += run.outcome == "delivered"
        print(f"   {label:14s} {done:4d} / {seeds - done:4d}")


def random_instances(count: int) -> None:
    print(f"\n== random instances ({count} per size, 6 x 8, N = 3, smallest label): blocked runs")
    for robots in (3, 4):
        cases = [some_model(10_000 * robots + i, robots, 6, 8) for i in range(count)]
        base_blocked = None
        for label, kw in OPTIONS:
            blocked = 0
            for model, rms in cases:
                try:
                    sup = _supervisor(model, kw) if "_slack" in kw else OnlineSupervisor(model, rms, **kw)
                    run = run_supervisor(sup)
                except (api.BudgetExceeded, api.DiagnosticError):
                    blocked += 1
                    continue
                blocked += run.outcome == "blocked"
            if base_blocked is None:
                base_blocked = blocked
            resolved = base_blocked - blocked
            print(f"   {robots} robots  {label:14s} blocked {blocked:4d} / {count}"
                  f"   (resolves {resolved} of {base_blocked})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    model = api.load(str(ROOT / "specs" / "paper_case_study.des"))
    case_study_loop(model)
    random_runs(model, 50 if args.quick else 200)
    random_instances(50 if args.quick else 200)



if __name__ == "__main__":
    main()
