"""Online supervisor benchmark: time per decision, outcome, events and makespan.

In one run, on the same states:

1. the paper's case (specs/paper_case_study.des, N = 3): ours (window,
   factored into independent groups; and one product of all windows), the
   horizon reading, Chung et al.'s baseline (truncate the full 21,250-state
   plant at each state) and libFAUDES doing the same window step
   (``faudes.Parallel`` of the windows + ``faudes.SupCon``);
2. fleets of 4, 6, 8, 10 and 20 robots on a 15 x 20 warehouse for N = 2..4,
   in the configuration recommended for fleets (horizon reading,
   decomposition, the ``rescue`` blocking answer, progress-aware choice) and
   with the window reading (same options) where its products fit;
   libFAUDES repeats the window step for the states our window run visits
   while a group product stays under 20,000 states;
3. events and makespan (grid moves only, robots moving at once, one tick per
   move, from the run's event order: lookahead_dsl.online.metrics) against a
   sum-of-costs optimal plan from CBS (benchmarks/cbs.py) on the same path
   models, counted the same way, and the 1.5 s / n budget.

Run from the repository root: ``python benchmarks/online.py [--quick]``.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from cbs import cbs  # noqa: E402

from lookahead_dsl import api  # noqa: E402
from lookahead_dsl.automata import truncate  # noqa: E402
from lookahead_dsl.online import ChungBaseline, OnlineSupervisor, run_supervisor  # noqa: E402
from lookahead_dsl.online.metrics import makespan_lower_bound, schedule  # noqa: E402
from lookahead_dsl.semantics.model import Lookahead, Model, Mutex, Rack, Robot, Task, Warehouse  # noqa: E402
from lookahead_dsl.warehouse.robots import robot_models  # noqa: E402

EV3_CELL_SECONDS = 1.5


def ms(x: float) -> str:
    return f"{x * 1000:8.3f}"


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def med_max(ts):
    return (statistics.median(ts), max(ts)) if ts else (float("nan"), float("nan"))


# -- makespan -----------------------------------------------------------------


def cbs_grid_makespan(rms, paths, outside) -> int:
    """A CBS plan's makespan over grid moves only, as the package counts a run's.

    CBS spends a tick on the move in from the waiting area (every robot's
    first move); the package's count does not, so every time shifts by one.
    """
    last = 0
    for rm, path in zip(rms, paths):
        moves = [
            t
            for t in range(1, len(path))
            if path[t] != path[t - 1] and rm.cells[path[t]] not in outside and rm.cells[path[t - 1]] not in outside
        ]
        last = max(last, max(moves, default=1) - 1)
    return last


# -- libFAUDES ----------------------------------------------------------------


def faudes_window_step(faudes, sup: OnlineSupervisor, state, cap=20000):
    """Parallel of the windows and SupCon for each group (None if over cap)."""
    from lookahead_dsl.online.baseline import reference_step

    sys.path.insert(0, str(ROOT / "tests"))
    from peers import to_faudes

    d = sup.decide(state)
    total = 0.0
    pos = {r: k for k, r in enumerate(sup.robot_ids)}
    for group in d.groups:
        rms = [sup.robot_model(r) for r in group]
        sub = [state[pos[r]] for r in group]
        size = 1
        for w in (sup.windows(state)[pos[r]] for r in group):
            size *= w.size
        if size > cap:
            return None
        ref = reference_step(rms, sub, sup.settings.n, "window", "optimistic", sup.mutex)
        windows = []
        for rm, s in zip(rms, sub):
            tr = truncate(rm.automaton, s, sup.settings.n)
            g = tr.automaton
            terminal = [
                i
                for i in range(g.num_states)
                if i in tr.exact or not g.delta[i] or tr.original[i] in rm.automaton.marked
            ]
            windows.append(to_faudes(faudes, api.Automaton(g.name, g.events, g.delta, 0, terminal)))
        spec = _spec(faudes, ref, to_faudes)
        t0 = time.perf_counter()
        plant = windows[0]
        for w in windows[1:]:
            nxt = faudes.System()
            faudes.Parallel(plant, w, nxt)
            plant = nxt
        out = faudes.System()
        faudes.SupCon(plant, spec, out)
        total += time.perf_counter() - t0
    return total


def _spec(faudes, ref, to_faudes):
    """K(q) from the kernel's reference step: clashing states removed, all marked."""
    k = ref.spec
    if k is None or k.is_empty():
        k = api.Automaton("K", ref.plant.events, [{}], 0, [])
    return to_faudes(faudes, k)


# -- the paper's case ------------------------------------------------------------


def paper_case(faudes, repeat: int) -> None:
    model = api.load(str(ROOT / "specs" / "paper_case_study.des"))
    print(
        "== paper case study: 3 robots, N = 3, optimistic (per-step ms: median / max over the run's "
        "states; ours: best of --repeat fresh runs per state)"
    )
    run = api.run(model)
    states = [OnlineSupervisor(model).state_at(s.state) for s in run.steps]
    print(f"   run: {run.outcome}, {run.events_fired} events, largest SUP {run.max_supervisor_states}")
    rows = []
    for label, kw in (
        ("ours window (groups)", {}),
        ("ours window (one product)", {"factor": False}),
        ("ours horizon", {"reading": "horizon"}),
    ):
        reps = []
        for _ in range(repeat):
            sup = OnlineSupervisor(model, **kw)  # fresh caches each repetition
            reps.append([timed(sup.decide, q)[1] for q in states])
        rows.append((label, [min(r) for r in zip(*reps)]))  # per step: best of the repetitions
    (base, build) = timed(
        lambda: ChungBaseline(
            [OnlineSupervisor(model).robot_model(r) for r in (1, 2, 3)], OnlineSupervisor(model).mutex
        )
    )
    rows.append(("Chung baseline (f^N of full plant)", [timed(base.step, q, 3)[1] for q in states]))
    if faudes is not None:
        sup = OnlineSupervisor(model)
        rows.append(("libFAUDES Parallel+SupCon (window)", [faudes_window_step(faudes, sup, q) for q in states]))
    ours = statistics.median(rows[0][1])
    for label, ts in rows:
        m, x = med_max(ts)
        print(f"   {label:38s} {ms(m)} / {ms(x)}   x{m / ours:7.1f} of ours   outcome {run.outcome}")
    print(
        f"   (Chung baseline also built the full plant once: {base.plant.num_states} states in {build * 1000:.0f} ms)"
    )


# -- fleets -------------------------------------------------------------------


def fleet_model(n: int, seed: int, rows: int = 15, cols: int = 20) -> Model:
    """n random tasks on a rows x cols warehouse with four rows of racks."""
    rng = random.Random(seed)
    racks = [r * cols + c + 1 for r in (2, 5, 8, 11) for c in range(cols) if c % 4 in (1, 2)]
    starts = rng.sample(range(1, cols + 1), n)
    goals = rng.sample(range((rows - 1) * cols + 1, rows * cols + 1), n)
    items = rng.sample(racks, n)
    return Model(
        f"fleet{n}",
        Warehouse(rows, cols, racks=tuple(Rack(c) for c in racks)),
        robots=tuple(Robot(k + 1, (Task(starts[k], items[k], goals[k]),)) for k in range(n)),
        mutex=(Mutex(),),
        lookahead=Lookahead(choice="progress"),
    )


FLEET = dict(reading="horizon", decompose=True, guard="rescue", choice="progress")
# (robots, N) where the window reading's worst decision took many seconds.
WINDOW_TOO_SLOW = {(8, 4), (10, 2), (10, 4), (20, 2), (20, 3), (20, 4), (10, 3)}


def fleet_row(model, rms, n, kw, faudes=None):
    sup = OnlineSupervisor(model, rms, n=n, **kw)
    try:
        run, total = timed(run_supervisor, sup)
    except api.BudgetExceeded:
        return None
    med, mx = run.step_seconds()
    span = schedule(run, sup.mutex.exempt).makespan
    rescues = sum(1 for s in run.steps if s.note and "rescue" in s.note)
    fa = None
    if faudes is not None and kw.get("reading") == "window":
        probe = OnlineSupervisor(model, rms, n=n, **kw)
        ts = [faudes_window_step(faudes, probe, probe.state_at(s.state)) for s in run.steps[::5]]
        ts = [t for t in ts if t is not None]
        fa = statistics.median(ts) if ts else None
    return run, med, mx, span, rescues, fa


def fleets(faudes, sizes, depths, seed: int, cbs_limit: int) -> None:
    print("\n== fleets on a 15 x 20 warehouse (per-step ms: median / max; budget 1.5 s / n)")
    print(
        "   robots N  config                 outcome    events makespan  median      max   rescues  budget  faudes-med"
    )
    for n_robots in sizes:
        model = fleet_model(n_robots, seed)
        rms = robot_models(model)
        bound = 1
        for rm in rms:
            bound *= rm.automaton.num_states
        print(
            f"   {n_robots:6d} -  Chung baseline: the full plant has up to {bound:.2e} states "
            f"(budget 2e6): {'skipped' if bound > 2_000_000 else 'fits'}"
        )
        outside = frozenset({0, model.warehouse.delivery_cell})
        plan = cbs(rms, outside, node_limit=cbs_limit)
        lower = makespan_lower_bound(rms, outside)
        for n in depths:
            for label, kw in (
                ("horizon+decomp+rescue", FLEET),
                ("window+decomp+rescue", dict(FLEET, reading="window")),
            ):
                if kw["reading"] == "window" and (n_robots, n) in WINDOW_TOO_SLOW:
                    print(
                        f"   {n_robots:6d} {n}  {label:22s} skipped (a trial run went over the "
                        "2,000,000-state budget or took seconds per decision)"
                    )
                    continue
                got = fleet_row(model, rms, n, kw, faudes if n == 3 else None)
                if got is None:
                    print(f"   {n_robots:6d} {n}  {label:22s} over budget (a window product above 2,000,000 states)")
                    continue
                run, med, mx, span, rescues, fa = got
                budget = EV3_CELL_SECONDS / n_robots
                ok = "ok" if mx <= budget else ("median ok" if med <= budget else "over")
                fas = f"{fa * 1000:9.3f}" if fa is not None else "        -"
                print(
                    f"   {n_robots:6d} {n}  {label:22s} {run.outcome:10s} {run.events_fired:6d} "
                    f"{span:8d} {ms(med)} {ms(mx)} {rescues:8d}  {ok:9s} {fas}"
                )
        if plan is not None:
            paths, _, nodes = plan
            span = cbs_grid_makespan(rms, paths, outside)
            events = sum(sum(1 for a, b in zip(p, p[1:]) if a != b) for p in paths)
            print(
                f"   {n_robots:6d} -  CBS (sum-of-costs optimal)        {events:6d} {span:8d}   "
                f"(lower bound {lower}, {nodes} CT nodes)"
            )
        else:
            print(
                f"   {n_robots:6d} -  CBS gave up after {cbs_limit} constraint-tree nodes "
                f"(lower bound on makespan {lower})"
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="4, 6 and 10 robots, N = 3 only")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cbs-nodes", type=int, default=3000)
    args = ap.parse_args()
    try:
        import faudes
    except ImportError:
        faudes = None
        print("(libFAUDES not installed: its columns are skipped)")
    paper_case(faudes, args.repeat)
    sizes = (4, 6, 10) if args.quick else (4, 6, 8, 10, 20)
    depths = (3,) if args.quick else (2, 3, 4)
    fleets(faudes, sizes, depths, args.seed, args.cbs_nodes)


if __name__ == "__main__":
    main()
