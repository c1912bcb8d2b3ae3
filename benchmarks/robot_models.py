"""Robot models of the MovingAI warehouse: 1,000 robots on the 161 x 63 map.

Times, in one run: reading the map and scenario, the model, writing the
spec text, and building every robot's model (``robot_models``, all shortest
paths start -> goal).  The peer is the plain networkx form of the same
leg, measured on a sample in the same run: the grid graph built for the
robot and its shortest-path DAG from two breadth-first searches over the
whole map (``grid.shortest_path_dag``), which is what each robot cost
before the flat grid and the A* search.  CPU seconds (``process_time``),
medians of ``--runs``.

    python benchmarks/robot_models.py [--robots 1000] [--runs 3] [--sample 50]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lookahead_dsl.importers import movingai_model, movingai_spec, read_map, read_scenario  # noqa: E402
from lookahead_dsl.warehouse import robot_models  # noqa: E402
from lookahead_dsl.warehouse.grid import grid_graph, shortest_path_dag  # noqa: E402

DATA = ROOT / "benchmarks" / "data"
MAP = DATA / "warehouse-10-20-10-2-1.map"
SCEN = DATA / "warehouse-10-20-10-2-1-random-1.scen"


def cpu_median(fn, runs: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(runs):
        start = time.process_time()
        result = fn()
        times.append(time.process_time() - start)
    return statistics.median(times), result


def networkx_peer(model, sample: int) -> float:
    """Seconds per robot of the networkx form: its grid graph and DAG."""
    def legs():
        for robot in model.robots[:sample]:
            task = robot.tasks[0]
            shortest_path_dag(grid_graph(model.warehouse), task.start, task.goal)
    start = time.process_time()
    legs()
    return (time.process_time() - start) / sample


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sample", type=int, default=50, help="robots the networkx peer builds")
    args = ap.parse_args()
    read, (grid, agents) = cpu_median(lambda: (g := read_map(str(MAP)), read_scenario(str(SCEN), g)), args.runs)
    make, done = cpu_median(lambda: movingai_model(grid, agents, robots=args.robots, scenario=str(SCEN)),
                            args.runs)
    write, text = cpu_median(lambda: movingai_spec(done), args.runs)
    build, models = cpu_median(lambda: robot_models(done.model), args.runs)
    peer = networkx_peer(done.model, min(args.sample, args.robots))
    states = sum(rm.automaton.num_states for rm in models)
    calibrate, _ = cpu_median(lambda: sum(range(10_000_000)), args.runs)
    n = len(models)
    print(f"map {MAP.name}: {grid.width} x {grid.height}, {grid.free_count:,} free cells; {n:,} robots")
    print(f"read map + scenario: {read * 1000:.1f} ms; model: {make * 1000:.1f} ms; "
          f"spec text: {write * 1000:.1f} ms ({len(text):,} bytes, {len(text.splitlines()):,} lines)")
    print(f"robot models: {build:.2f} s CPU for {n:,} robots ({build / n * 1000:.2f} ms each, "
          f"{states / n:.0f} states each on average, {states:,} in all)")
    print(f"networkx peer (grid graph + two-search DAG, {min(args.sample, n)} robots): "
          f"{peer * 1000:.1f} ms each; ratio {peer / (build / n):.0f}x")
    print(f"machine: sum(range(10**7)) takes {calibrate:.2f} s CPU here")
    return 0


if __name__ == "__main__":
    sys.exit(main())
