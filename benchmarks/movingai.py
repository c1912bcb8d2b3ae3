"""The MovingAI warehouse at fleet size: 1,000 robots on the 161 x 63 map.

Times, in one run: reading the map and scenario, the model, writing the
spec text, loading it back (parse and checks),
every robot's model (``robot_models``: all shortest paths start -> goal),
and ``render --grid`` (DOT text, then Graphviz to SVG).  Peers, measured in
the same run:

- robot models: the plain networkx form of one leg, on a sample: the grid
  graph built for the robot and its DAG from two breadth-first searches
  over the whole map (``grid.shortest_path_dag``), what each robot cost
  before the flat grid and its A* search;
- the picture: the numbered drawing (one box, badge and arrow per cell and
  move) of ``--peer-robots`` robots, which the overview replaces on grids
  this large.

CPU seconds of this process (``process_time``; Graphviz runs in a child, so
its part is wall time), medians of ``--runs``.

    python benchmarks/movingai.py [--robots 1000] [--runs 3] [--sample 50] [--peer-robots 50]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lookahead_dsl.diagnostics import DiagnosticError  # noqa: E402
from lookahead_dsl.export.grid import grid_dot, numbered_dot  # noqa: E402
from lookahead_dsl.export.render import render_grid  # noqa: E402
from lookahead_dsl.importers import movingai_model, movingai_spec, read_map, read_scenario  # noqa: E402
from lookahead_dsl.semantics import load_text  # noqa: E402
from lookahead_dsl.warehouse import robot_models  # noqa: E402
from lookahead_dsl.warehouse.grid import grid_graph, shortest_path_dag  # noqa: E402

DATA = ROOT / "benchmarks" / "data"
MAP = DATA / "warehouse-10-20-10-2-1.map"
SCEN = DATA / "warehouse-10-20-10-2-1-random-1.scen"


def median(fn, runs: int, clock=time.process_time) -> tuple[float, object]:
    times, result = [], None
    for _ in range(runs):
        start = clock()
        result = fn()
        times.append(clock() - start)
    return statistics.median(times), result


def networkx_peer(model, sample: int) -> float:
    """CPU seconds per robot of the networkx form: its grid graph and DAG."""
    start = time.process_time()
    for robot in model.robots[:sample]:
        task = robot.tasks[0]
        shortest_path_dag(grid_graph(model.warehouse), task.start, task.goal)
    return (time.process_time() - start) / sample


def load_back(text: str) -> str:
    """CPU seconds of loading the spec text (parse and checks), once."""
    try:
        seconds, _ = median(lambda: load_text(text, "w.des"), 1)
    except DiagnosticError as exc:
        return f"refused ({exc.diagnostics[0].code})"
    return f"{seconds:.2f} s"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sample", type=int, default=50, help="robots the networkx peer builds")
    ap.add_argument("--peer-robots", type=int, default=50, help="robots of the numbered drawing")
    args = ap.parse_args()
    read, (grid, agents) = median(lambda: (g := read_map(str(MAP)), read_scenario(str(SCEN), g)), args.runs)
    make, done = median(lambda: movingai_model(grid, agents, robots=args.robots, scenario=str(SCEN)), args.runs)
    write, text = median(lambda: movingai_spec(done), args.runs)
    build, models = median(lambda: robot_models(done.model), args.runs)
    peer = networkx_peer(done.model, min(args.sample, args.robots))
    n, states = len(models), sum(rm.automaton.num_states for rm in models)
    print(f"map {MAP.name}: {grid.width} x {grid.height}, {grid.free_count:,} free cells; {n:,} robots")
    print(
        f"read map + scenario {read * 1000:.0f} ms; model {make * 1000:.0f} ms; spec text {write * 1000:.0f} ms "
        f"({len(text):,} bytes, {len(text.splitlines()):,} lines); load the spec: {load_back(text)}"
    )
    print(
        f"robot models: {build:.2f} s for {n:,} robots ({build / n * 1000:.2f} ms each, "
        f"{states / n:.0f} states each, {states:,} in all)"
    )
    print(f"  networkx peer ({min(args.sample, n)} robots): {peer * 1000:.1f} ms each; ratio {peer / (build / n):.0f}x")
    dot_s, dot = median(lambda: grid_dot(done.model, models), args.runs)
    svg_s, svg = median(lambda: render_grid(done.model, models, "svg"), args.runs, time.perf_counter)
    print(f"render --grid: DOT {dot_s:.2f} s ({len(dot):,} bytes); SVG {svg_s:.2f} s wall ({len(svg):,} bytes)")
    few = models[: args.peer_robots]
    numbered_s, numbered = median(lambda: numbered_dot(done.model, few), 1)
    print(
        f"  numbered drawing of {len(few)} robots (peer): DOT {numbered_s:.2f} s ({len(numbered):,} bytes); "
        f"ratio of DOT sizes {len(numbered) / len(dot):.0f}x with {n // max(1, len(few))}x fewer robots"
    )
    calibrate, _ = median(lambda: sum(range(10_000_000)), args.runs)
    print(f"machine: sum(range(10**7)) takes {calibrate:.2f} s CPU here")
    return 0


if __name__ == "__main__":
    sys.exit(main())
