"""The supervisor at fleet size: the MovingAI warehouse, 100 to 1,000 robots.

For each n, the first n agents of random-1 on warehouse-10-20-10-2-1
(benchmarks/data/, imported with ``lookahead_dsl.importers`` as
``lookahead import movingai`` does) run with the imported spec's own
lookahead line (the ``local`` reading, ``guard rescue``, and ``admit K``
above 142 robots), robots moving at once (``lookahead_dsl.online.parallel``):

- outcome, events (grid moves plus the moves in and out);
- seconds of supervisor work per decision (every check of a move until it
  started, and its ``done``), CPU seconds of the process (``process_time``:
  on a shared machine wall time mostly measures the other work): p50, p99
  and max against the budget 1.5 s / n;
- makespan: ticks until the last grid move ends, one tick per grid move,
  robots moving at once, a moving robot holding both its cells, the moves
  in from the waiting area and out to the delivery taking no tick; sum of
  costs: per robot the tick its last grid move ends (waiting included);
  against the lower bound (the longest shortest path, in grid moves) and
  LaCAM3's figures;
- peak memory: the peak resident size of the process that ran that n
  (each n runs in a child process of its own); setup time: reading the files and the model
  (import), every robot's model, and the supervisor.

LaCAM3 (C++, offline, first solution, 2 cores; figures of its authors'
public build on the same instances, quoted here) plans with agents parked at
their goals and lets an agent follow another into a cell it leaves in the
same step; we do neither (a robot leaves for the delivery, a moving robot
holds both cells), so its makespans are under a looser rule.  Its makespan
counts steps from all agents at their starts to all at their goals.

    python benchmarks/fleet.py [--robots 100,250,500,1000] [--lookahead 3] [--max-ticks 3000]
                               [--choice progress,late] [--admit spec,none,100] [--lanes no,yes]

``--choice`` runs each n with each of the choice policies given (default:
the imported spec's own), one row each, side by side; ``--admit`` likewise
with the importer's ``admit K`` (``spec``, the default), none, or K, and
``--lanes`` with the map imported as is (``no``, the default) or with
``--lanes`` (every corridor one cell wide one-way).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lookahead_dsl.importers import IMPORT_LOOKAHEAD, lookahead_line, movingai_model, read_map, read_scenario  # noqa: E402
from lookahead_dsl.online import OnlineSupervisor  # noqa: E402
from lookahead_dsl.online.parallel import run_parallel  # noqa: E402
from lookahead_dsl.online.policy import moves_to_marker  # noqa: E402
from lookahead_dsl.semantics.model import Lookahead  # noqa: E402
from lookahead_dsl.semantics.options import CHOICES, GUARDS, require  # noqa: E402
from lookahead_dsl.warehouse import robot_models  # noqa: E402

DATA = ROOT / "benchmarks" / "data"
MAP = DATA / "warehouse-10-20-10-2-1.map"
SCEN = DATA / "warehouse-10-20-10-2-1-random-1.scen"
# LaCAM3 on the first n agents of random-1 (see the module docstring):
# n -> (seconds to plan, makespan); its lower bound is 198 at every n.
LACAM3 = {100: (0.9, 198), 500: (2.3, 212), 1000: (6.7, 348)}


def setup(n: int, lookahead: Lookahead = IMPORT_LOOKAHEAD, admit: str = "spec", lanes: bool = False):
    """The model, the robot models and the supervisor, and the seconds each took;
    ``admit``: the importer's ``admit K`` (``spec``), none, or K; ``lanes``:
    imported with ``--lanes``."""
    t0 = time.perf_counter()
    grid = read_map(str(MAP))
    agents = read_scenario(str(SCEN), grid)
    model = movingai_model(grid, agents, robots=n, lookahead=lookahead, lanes=lanes).model
    if admit != "spec":
        model = replace(model, lookahead=replace(model.lookahead, admit=None if admit == "none" else int(admit)))
    t1 = time.perf_counter()
    rms = robot_models(model)
    t2 = time.perf_counter()
    sup = OnlineSupervisor(model, rms)
    t3 = time.perf_counter()
    return sup, (t1 - t0, t2 - t1, t3 - t2)


def lower_bound(sup: OnlineSupervisor) -> int:
    """The longest shortest path in grid moves (the moves in and out aside)."""
    out = 0
    for r in sup.robot_ids:
        g = sup.robot_model(r).automaton
        out = max(out, moves_to_marker(g.delta, g.marked)[g.initial] - 2)
    return out


def schedule_figures(sup: OnlineSupervisor, events) -> tuple[int, int]:
    """Makespan and sum of costs of a parallel run's trace events (see the
    module docstring)."""
    exempt = sup.mutex.exempt
    last: dict[int, int] = {}
    for e in events:
        if e.source not in exempt and e.target not in exempt:
            last[e.robot] = max(last.get(e.robot, 0), e.tick + 1)
    return max(last.values(), default=0), sum(last.values())


def percentile(sorted_values: list[float], q: float) -> float:
    if not sorted_values:
        return 0.0
    return sorted_values[min(len(sorted_values) - 1, int(q * len(sorted_values)))]


def ms(x: float) -> str:
    return f"{x * 1000:.2f}"


def row(n: int, lookahead: Lookahead, max_ticks: int, admit: str = "spec", lanes: bool = False) -> dict:
    sup, (load, models, build) = setup(n, lookahead, admit, lanes)
    t0 = time.perf_counter()
    run = run_parallel(sup, max_ticks=max_ticks, clock=time.process_time)
    wall = time.perf_counter() - t0 - run.setup_seconds
    events = run.trace.events
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    secs = sorted(e.seconds or 0.0 for e in events)
    span, soc = schedule_figures(sup, events)
    rescues = sum(1 for e in events if e.note)
    sizes = [s for e in events for s in e.sizes]
    return {
        "n": n,
        "admit": sup.settings.admit,
        "lanes": lanes,
        "outcome": run.outcome,
        "largest_local": max(sizes, default=0),
        "locals_per_event": len(sizes) / max(1, len(events)),
        "events": len(events),
        "rescues": rescues,
        "p50": percentile(secs, 0.5),
        "p99": percentile(secs, 0.99),
        "max": secs[-1] if secs else 0.0,
        "budget": 1.5 / n,
        "makespan": span,
        "soc": soc,
        "lower": lower_bound(sup),
        "wall": wall,
        "peak": peak,
        "load": load,
        "models": models,
        "build": build,
        "plan": run.setup_seconds,
        "guard": sup.settings.guard,
    }


def one(n: int, lookahead: int, max_ticks: int, choice: str, admit: str, lanes: bool, guard: str = "spec") -> None:
    """One n, in this process: its row as JSON on stdout."""
    line = replace(IMPORT_LOOKAHEAD, n=lookahead, choice=require(choice, CHOICES, "choice policy"))
    if guard != "spec":
        line = replace(line, guard=require(guard, GUARDS, "guard"))
    print(json.dumps({**row(n, line, max_ticks, admit, lanes), "choice": choice}))


def show(r: dict) -> None:
    lacam = LACAM3.get(r["n"])
    ref = f"{r['lower']}, {lacam[1]}" if lacam else f"{r['lower']}, -"
    ok = "ok" if r["p99"] <= r["budget"] else "over"
    print(
        f"{r['n']:5} {'yes' if r['lanes'] else 'no':>5} {r['guard']:6} {r['admit'] or '-':>5} {r['choice']:9} {r['outcome']:10} {r['events']:6} {r['rescues']:7} {ms(r['p50']):>8} {ms(r['p99']):>8} "
        f"{ms(r['max']):>8} {ms(r['budget']):>6} {ok:4} {r['makespan']:5} ({ref}) "
        f"x{r['makespan'] / max(1, r['lower']):.2f}  {r['soc']:9}  {r['wall']:6.1f}  "
        f"{r['peak'] / 2**20:7.0f}  {r['load'] + r['models'] + r['build'] + r['plan']:.1f} "
        f"({r['load']:.1f} + {r['models']:.1f} + {r['build']:.1f} + {r['plan']:.1f})",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", default="100,250,500,1000")
    ap.add_argument("--lookahead", type=int, default=3)
    ap.add_argument("--max-ticks", type=int, default=3000)
    ap.add_argument("--choice", default=IMPORT_LOOKAHEAD.choice, help="choice policies, comma-separated")
    ap.add_argument(
        "--admit", default="spec", help="admit K values, comma-separated: spec (the importer's), none, or K"
    )
    ap.add_argument(
        "--lanes", default="no,yes", help="no, yes or no,yes: import with --lanes (one-way corridors), or both"
    )
    ap.add_argument("--guard", default="spec", help="guards, comma-separated: spec (the importer's) or a guard")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)  # run one n here (a child)
    args = ap.parse_args()
    admits = args.admit.split(",")
    for a in admits:
        if a not in ("spec", "none") and not (a.isdigit() and int(a) >= 1):
            ap.error(f"--admit: {a!r} is not spec, none or a number of robots")
    lanes = args.lanes.split(",")
    if not set(lanes) <= {"no", "yes"}:
        ap.error(f"--lanes: {args.lanes!r} is not no, yes or no,yes")
    if args.one:
        one(args.one, args.lookahead, args.max_ticks, args.choice, admits[0], lanes[0] == "yes", args.guard)
        return
    line = lookahead_line(replace(IMPORT_LOOKAHEAD, n=args.lookahead))
    print(
        f"warehouse-10-20-10-2-1, random-1, the imported spec's line `{line}` (and `admit K` where the importer "
        "writes it); robots moving at once; "
        "the machine is shared (2 cores): per decision CPU seconds, run and setup wall seconds"
    )
    print(
        "    n lanes guard  admit choice    outcome    events rescues   p50 ms   p99 ms   max ms budget ms  makespan (LB, LaCAM3)"
        "   sum of costs  run s  peak MiB  setup s (load + models + supervisor + plan)"
    )
    guards = args.guard.split(",")
    for g in guards:
        if g != "spec" and g not in GUARDS:
            ap.error(f"--guard: {g!r} is not spec or one of {', '.join(GUARDS)}")
    runs = (
        (int(x), c, a, w, g)
        for x in args.robots.split(",")
        for w in lanes
        for g in guards
        for c in args.choice.split(",")
        for a in admits
    )
    for n, choice, admit, lane, guard in runs:
        out = subprocess.run(
            [
                sys.executable,
                __file__,
                "--one",
                str(n),
                "--lookahead",
                str(args.lookahead),
                "--max-ticks",
                str(args.max_ticks),
                "--choice",
                choice,
                "--admit",
                admit,
                "--lanes",
                lane,
                "--guard",
                guard,
            ],
            capture_output=True,
            text=True,
            check=True,
        )
        show(json.loads(out.stdout.strip().splitlines()[-1]))


if __name__ == "__main__":
    main()
