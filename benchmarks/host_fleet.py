"""`lookahead serve` with a simulated fleet on the MovingAI warehouse map, over loopback.

For each fleet size n: the first n agents of warehouse-10-20-10-2-1 random-1
(or of a ``--crop`` of the map) are imported as a spec, `lookahead serve` is
started on it as a child process (port 0, a run log), and n simulated robots
(tests/fleet_robots.py: one asyncio loop in this process, one TCP connection
per robot, each move taking ``--move`` seconds) carry out its permits.  The
soft limit of open files is raised for the robots' sockets (the server, a
child, inherits it).  Printed per run:

- the outcome, robots delivered (their last ``done`` at the delivery), events;
- the server's decision latency per event (from reading a ``done`` to the
  permits it lets go: check, record, apply, decide), p50 / p99 / max against
  the budget 1.5 s / n, the p99 and max of the part spent outside the
  supervisor (what the host adds), the CPU time of the same (which other
  processes on a loaded machine do not inflate), and the time from a ``done``
  to its permits on the wire (the group commit's ``fsync`` included);
- the moves-in-flight rule, checked from the log alone
  (tests/fleet_log_check.py): no two robots holding one cell, a moving robot
  holding both its cells; the most permits under way at once;
- log bytes and records per event, the server's setup time (until it
  listens), the wall time of the run, the server's peak RSS.

    python benchmarks/host_fleet.py [--robots 20,50,100] [--crop X0,Y0,X1,Y1] [--move 0.05] [--lanes]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from fleet_robots import FleetRun, serve_fleet  # noqa: E402

from lookahead_dsl import api  # noqa: E402
from lookahead_dsl.importers.movingai_warehouse import IMPORT_LOOKAHEAD  # noqa: E402
from lookahead_dsl.importers.movingai_warehouse import lookahead_line as spec_line  # noqa: E402
from lookahead_dsl.semantics.model import Lookahead  # noqa: E402

DATA = ROOT / "benchmarks" / "data"
MAP = DATA / "warehouse-10-20-10-2-1.map"
SCEN = DATA / "warehouse-10-20-10-2-1-random-1.scen"
MOVE_BUDGET = 1.5  # seconds per move of a real robot; the decision budget is this / n


def lookahead_line(reading: str) -> Lookahead:
    """The importer's lookahead line (the ``local`` reading), or the same with
    the ``horizon`` reading and ``decompose`` (the line for tens of robots)."""
    if reading == "local":
        return IMPORT_LOOKAHEAD
    return replace(
        IMPORT_LOOKAHEAD, reading="horizon", decompose=True, written=(*IMPORT_LOOKAHEAD.written, "decompose")
    )


def import_spec(robots: int, crop, out: Path, reading: str = "local", lanes: bool = False):
    """The spec of the first ``robots`` agents (of the crop), written to ``out``."""
    grid = api.read_movingai_map(str(MAP))
    agents = api.read_movingai_scenario(str(SCEN), grid)
    done = api.movingai_model(
        grid,
        agents,
        robots=robots,
        crop=crop,
        scenario=str(SCEN),
        file=str(out),
        lookahead=lookahead_line(reading),
        lanes=lanes,
    )
    out.write_text(api.movingai_spec(done), encoding="utf-8", newline="\n")
    return done.model


async def one_run(
    robots: int,
    crop,
    move_s: float,
    heartbeat: float,
    timeout: float,
    tmp: Path,
    profile: Path | None = None,
    reading: str = "local",
    lanes: bool = False,
) -> FleetRun:
    spec, log = tmp / f"fleet-{robots}.des", tmp / f"fleet-{robots}.jsonl"
    model = import_spec(robots, crop, spec, reading, lanes)
    print(f"n = {robots}: the spec's line `{spec_line(model.lookahead)}`", flush=True)
    prof = profile / f"serve-{robots}.prof" if profile else None
    return await serve_fleet(spec, model, log, move_s, heartbeat, timeout, prof)


def show(o: FleetRun, move_s: float) -> None:
    budget = MOVE_BUDGET / o.robots * 1000
    c = o.log
    print(
        f"n = {o.robots}: {o.summary.split(';')[0]}; {o.delivered} of {o.robots} robots delivered "
        f"(log: {len(c.delivered)}), {c.events:,} events"
    )
    if len(o.figures) >= 3:
        p50, p99, mx = o.figures[:3]
        own = (
            (
                f"\n  outside the supervisor p99 {o.figures[3]:.2f} ms, max {o.figures[4]:.2f} ms; CPU time "
                f"per decision p50 {o.figures[5]:.2f} ms, p99 {o.figures[6]:.2f} ms "
                f"({'within' if o.figures[6] <= budget else 'OVER'} the budget)"
            )
            if len(o.figures) >= 7
            else ""
        )
        if len(o.figures) == 9:
            own += f"\n  from a done to its permits sent (group commit's fsync included) p50 {o.figures[7]:.2f} ms, p99 {o.figures[8]:.2f} ms"
        print(
            f"  decision latency p50 {p50:.2f} ms, p99 {p99:.2f} ms, max {mx:.2f} ms; budget 1.5 s / n = "
            f"{budget:.2f} ms: p99 {'within' if p99 <= budget else 'OVER'} ({p99 / budget:.2f}x){own}"
        )
    if o.errors:
        print("  errors sent to robots (each came back): " + ", ".join(f"{k} {v}" for k, v in sorted(o.errors.items())))
    rule = "kept" if not c.violations else f"BROKEN {len(c.violations)} times, first: {c.violations[0]}"
    print(f"  moves in flight: rule {rule}; at most {c.most_moving} robots moving at once")
    per = c.bytes_per_event
    print(
        f"  log {c.bytes:,} B: {per:.0f} B and {c.records / max(1, c.events):.1f} records per event; "
        f"setup {o.setup_s:.1f} s, run {o.wall_s:.1f} s wall ({move_s * 1000:.0f} ms per move, "
        f"{MOVE_BUDGET / move_s:.0f}x faster than 1.5 s), server peak RSS {o.peak_rss / 2**20:.0f} MiB"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", default="20,50,100", help="fleet sizes, comma separated")
    ap.add_argument("--crop", default=None, metavar="X0,Y0,X1,Y1", help="a rectangle of the map")
    ap.add_argument("--move", type=float, default=0.05, help="seconds per simulated move")
    ap.add_argument("--heartbeat", type=float, default=1.0, help="heartbeat period (s) of server and robots")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds a run may take")
    ap.add_argument(
        "--reading",
        choices=("local", "horizon"),
        default="local",
        help="local: the importer's line; horizon: the same with the horizon reading and decompose",
    )
    ap.add_argument(
        "--profile",
        type=Path,
        default=None,
        metavar="DIR",
        help="run the server under cProfile, writing DIR/serve-N.prof",
    )
    ap.add_argument("--lanes", action="store_true", help="import with --lanes (every corridor one-way)")
    args = ap.parse_args()
    crop = None
    if args.crop:
        from lookahead_dsl.importers import Crop

        crop = Crop(*(int(p) for p in args.crop.split(",")))
    print(
        f"{MAP.name} {SCEN.name}{' crop ' + args.crop if crop else ''}{' with lanes' if args.lanes else ''}, "
        f"`{spec_line(lookahead_line(args.reading))}` (and `admit K` where the importer writes it); "
        f"{os.cpu_count()} cores (timings on a shared machine)"
    )
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(x) for x in args.robots.split(",")):
            show(
                asyncio.run(
                    one_run(
                        n,
                        crop,
                        args.move,
                        args.heartbeat,
                        args.timeout,
                        Path(tmp),
                        args.profile,
                        args.reading,
                        args.lanes,
                    )
                ),
                args.move,
            )


if __name__ == "__main__":
    main()
