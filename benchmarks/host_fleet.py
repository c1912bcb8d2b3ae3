"""`lookahead serve` with a simulated fleet on the MovingAI warehouse map, over loopback.

For each fleet size n: the first n agents of warehouse-10-20-10-2-1 random-1
(or of a ``--crop`` of the map) are imported as a spec, `lookahead serve` is
started on it as a child process (port 0, a run log), and n simulated robots
(tests/fleet_robots.py: one asyncio loop in this process, one TCP connection
per robot, each move taking ``--move`` seconds) carry out its permits.  The
soft limit of open files is raised for the robots' sockets (the server, a
child, inherits it).  Printed per run:

- the outcome, robots delivered (their last ``done`` at the delivery), events;
- the server's decision latency per event (from a ``done`` to the permits it
  lets go), p50 / p99 / max against the budget 1.5 s / n, and the p99 and max
  of the part spent outside the supervisor (what the host adds);
- the moves-in-flight rule, checked from the log alone
  (tests/fleet_log_check.py): no two robots holding one cell, a moving robot
  holding both its cells; the most permits under way at once;
- log bytes and records per event, the server's setup time (until it
  listens), the wall time of the run, the server's peak RSS.

    python benchmarks/host_fleet.py [--robots 20,50,100] [--crop X0,Y0,X1,Y1] [--move 0.05]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import re
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from fleet_log_check import LogCheck, check_log  # noqa: E402
from fleet_robots import SimFleet, raise_descriptor_limit  # noqa: E402
from lookahead_dsl import api  # noqa: E402

DATA = ROOT / "benchmarks" / "data"
MAP = DATA / "warehouse-10-20-10-2-1.map"
SCEN = DATA / "warehouse-10-20-10-2-1-random-1.scen"
MOVE_BUDGET = 1.5  # seconds per move of a real robot; the decision budget is this / n
_SUMMARY = re.compile(r"^(\w+): (\d+) events fired; decision latency median ([\d.]+) ms, "
                      r"p99 ([\d.]+) ms, max ([\d.]+) ms(?: \(outside the supervisor: "
                      r"p99 ([\d.]+) ms, max ([\d.]+) ms\))?")


@dataclass
class Outcome:
    robots: int
    summary: str
    figures: tuple[float, ...]  # p50, p99, max, host p99, host max (ms)
    log: LogCheck
    delivered: int
    setup_s: float
    wall_s: float
    peak_rss: int  # bytes


def import_spec(robots: int, crop, out: Path):
    """The spec of the first ``robots`` agents (of the crop), written to ``out``."""
    grid = api.read_movingai_map(str(MAP))
    agents = api.read_movingai_scenario(str(SCEN), grid)
    done = api.movingai_model(grid, agents, robots=robots, crop=crop, scenario=str(SCEN), file=str(out))
    out.write_text(api.movingai_spec(done), encoding="utf-8", newline="\n")
    return done.model


def peak_rss(pid: int) -> int | None:
    """The peak resident size of process ``pid`` so far (Linux), or None."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


async def one_run(robots: int, crop, move_s: float, heartbeat: float, timeout: float, tmp: Path,
                  profile: Path | None = None) -> Outcome:
    spec, log = tmp / f"fleet-{robots}.des", tmp / f"fleet-{robots}.jsonl"
    model = import_spec(robots, crop, spec)
    wh = model.warehouse
    ids = [r.id for r in model.robots]
    raise_descriptor_limit(2 * len(ids) + 256)
    t0 = time.perf_counter()
    proc = await asyncio.create_subprocess_exec(
        sys.executable, *(("-m", "cProfile", "-o", str(profile / f"serve-{robots}.prof")) if profile else ()),
        "-m", "lookahead_dsl", "serve", str(spec), "--port", "0", "--log", str(log),
        "--quiet", "--heartbeat", str(heartbeat), stdout=asyncio.subprocess.PIPE,
        stderr=asyncio.subprocess.DEVNULL, cwd=tmp)
    assert proc.stdout is not None
    first = (await proc.stdout.readline()).decode()
    port = int(re.search(r":(\d+) \(", first).group(1))  # type: ignore[union-attr]
    setup = time.perf_counter() - t0
    stop = asyncio.Event()
    sim = SimFleet(ids, port, wh.delivery_cell, move_s=move_s, heartbeat=heartbeat)
    robots_task = asyncio.create_task(sim.run(stop))
    rss = 0
    t1 = time.perf_counter()
    rest = asyncio.create_task(proc.stdout.read())
    while not rest.done() and time.perf_counter() - t1 < timeout:
        rss = max(rss, peak_rss(proc.pid) or 0)
        await asyncio.wait([rest], timeout=0.2)
    if not rest.done():
        proc.kill()
    out = (await rest).decode()
    wall = time.perf_counter() - t1
    await proc.wait()
    stop.set()
    await robots_task
    summary = out.strip().splitlines()[-1] if out.strip() else f"timed out after {timeout:.0f} s"
    m = _SUMMARY.match(summary)
    figures = tuple(float(g) for g in m.groups()[2:] if g is not None) if m else ()
    checked = check_log(log, wh.cols, wh.waiting, wh.delivery_cell)
    delivered = sum(1 for s in sim.robots.values() if s.delivered)
    return Outcome(len(ids), summary, figures, checked, delivered, setup, wall, rss)


def show(o: Outcome, move_s: float) -> None:
    budget = MOVE_BUDGET / o.robots * 1000
    c = o.log
    print(f"n = {o.robots}: {o.summary.split(';')[0]}; {o.delivered} of {o.robots} robots delivered "
          f"(log: {len(c.delivered)}), {c.events:,} events")
    if len(o.figures) >= 3:
        p50, p99, mx = o.figures[:3]
        own = f"; outside the supervisor p99 {o.figures[3]:.2f} ms, max {o.figures[4]:.2f} ms" \
            if len(o.figures) == 5 else ""
        print(f"  decision latency p50 {p50:.2f} ms, p99 {p99:.2f} ms, max {mx:.2f} ms; budget 1.5 s / n = "
              f"{budget:.2f} ms: p99 {'within' if p99 <= budget else 'OVER'} ({p99 / budget:.2f}x){own}")
    rule = "kept" if not c.violations else f"BROKEN {len(c.violations)} times, first: {c.violations[0]}"
    print(f"  moves in flight: rule {rule}; at most {c.most_moving} robots moving at once")
    per = c.bytes_per_event
    print(f"  log {c.bytes:,} B: {per:.0f} B and {c.records / max(1, c.events):.1f} records per event; "
          f"setup {o.setup_s:.1f} s, run {o.wall_s:.1f} s wall ({move_s * 1000:.0f} ms per move, "
          f"{MOVE_BUDGET / move_s:.0f}x faster than 1.5 s), server peak RSS {o.peak_rss / 2**20:.0f} MiB")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", default="20,50,100", help="fleet sizes, comma separated")
    ap.add_argument("--crop", default=None, metavar="X0,Y0,X1,Y1", help="a rectangle of the map")
    ap.add_argument("--move", type=float, default=0.05, help="seconds per simulated move")
    ap.add_argument("--heartbeat", type=float, default=1.0, help="heartbeat period (s) of server and robots")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds a run may take")
    ap.add_argument("--profile", type=Path, default=None, metavar="DIR",
                    help="run the server under cProfile, writing DIR/serve-N.prof")
    args = ap.parse_args()
    crop = None
    if args.crop:
        from lookahead_dsl.importers import Crop
        crop = Crop(*(int(p) for p in args.crop.split(",")))
    print(f"{MAP.name} {SCEN.name}{' crop ' + args.crop if crop else ''}; {os.cpu_count()} cores "
          "(timings on a shared machine)")
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(x) for x in args.robots.split(",")):
            show(asyncio.run(one_run(n, crop, args.move, args.heartbeat, args.timeout, Path(tmp),
                                     args.profile)), args.move)


if __name__ == "__main__":
    main()
