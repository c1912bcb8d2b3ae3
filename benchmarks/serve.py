"""The permit server with 20 simulated robots over loopback.

Serves ``specs/warehouse_20.des`` (20 robots, 9 x 22 grid, horizon reading)
to 20 light protocol clients (tests/host_clients.py: each move takes
``--move`` seconds) and prints the server's decision latency per event
(median and max: the time from a ``done`` to the permits it leads to being
sent) and the makespan.  The peer, measured in the same run, is the same
server allowed only one move at a time: the ratio shows what concurrent
permits buy.

Then the run log: its size per event, the records and syncs per event the
server's group commits made, and the journal alone writing the run's
records with one ``fsync`` per record (what the host did before group
commits) against one per batch of ``--batch`` records (robots reporting in
one turn of the event loop), in the same folder.

    python benchmarks/serve.py [--move 0.1] [--spec specs/warehouse_20.des]
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from host_clients import SimRobot  # noqa: E402

from lookahead_dsl import api  # noqa: E402
from lookahead_dsl.host import ServerOptions, serve  # noqa: E402


async def one_run(model, move_s: float, max_moving: int | None, log: str):
    ready = asyncio.Event()
    ports: dict[str, int] = {}

    def started(port, _view):
        ports["port"] = port
        ready.set()

    task = asyncio.create_task(
        serve(model, ServerOptions(port=0, heartbeat=2.0), log=log, started=started, max_moving=max_moving)
    )
    await ready.wait()
    stop = asyncio.Event()
    delivery = model.warehouse.delivery_cell
    robots = [SimRobot(r.id, ports["port"], move_s=move_s, delivery=delivery) for r in model.robots]
    t0 = time.perf_counter()
    jobs = [asyncio.create_task(r.run(stop)) for r in robots]
    result = await task
    makespan = time.perf_counter() - t0
    stop.set()
    await asyncio.gather(*jobs, return_exceptions=True)
    return result, makespan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default=str(ROOT / "specs" / "warehouse_20.des"))
    ap.add_argument("--move", type=float, default=0.1, help="seconds per simulated move")
    ap.add_argument("--batch", type=int, default=20, help="records per sync in the journal's peer")
    args = ap.parse_args()
    model = api.load(args.spec)
    print(
        f"{Path(args.spec).name}: {len(model.robots)} robots, "
        f"{model.warehouse.rows} x {model.warehouse.cols} grid, "
        f"lookahead {model.lookahead.n} {model.lookahead.attitude} {model.lookahead.reading}; "
        f"{args.move * 1000:.0f} ms per move"
    )
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, cap in (("concurrent", None), ("one at a time", 1)):
            result, makespan = asyncio.run(one_run(model, args.move, cap, str(Path(tmp) / "run.jsonl")))
            lat = result.stats.latencies
            rows.append((name, result, makespan, statistics.median(lat), max(lat)))
            log = Path(tmp) / "run.jsonl"
            rows[-1] += (log.stat().st_size, log.read_bytes().count(b"\n"))
        per_record, per_batch = journal_speed(Path(tmp) / "run.jsonl", args.batch)
    for name, result, makespan, med, mx, size, lines in rows:
        print(
            f"{name:>14}: {result.outcome}, {result.events_fired} events, makespan {makespan:.2f} s, "
            f"decision latency per event median {med * 1000:.2f} ms, max {mx * 1000:.2f} ms"
        )
        n = result.events_fired
        print(
            f"{'':>14}  log {size:,} B: {size / n:.0f} B per event, {lines / n:.1f} records and "
            f"{result.stats.syncs / n:.2f} syncs per event"
        )
    print(f"makespan ratio one-at-a-time / concurrent: {rows[1][2] / rows[0][2]:.2f}")
    print(
        f"journal: {per_record * 1e6:.0f} us per record syncing each, {per_batch * 1e6:.0f} us per record "
        f"in batches of {args.batch}: ratio {per_record / per_batch:.1f}"
    )


def journal_speed(log: Path, batch: int) -> tuple[float, float]:
    """Seconds per record writing ``log``'s records again, syncing each / each batch."""
    from lookahead_dsl.host.journal import Journal, read_journal

    records = [r for r in read_journal(log) if r.durable][:600]
    times = []
    for size in (1, batch):
        out = log.with_name(f"again-{size}.jsonl")
        journal = Journal(out)
        t0 = time.perf_counter()
        for i, rec in enumerate(records, start=1):
            journal.append(rec)
            if i % size == 0:
                journal.commit()
        journal.close()
        times.append((time.perf_counter() - t0) / len(records))
    return times[0], times[1]


if __name__ == "__main__":
    main()
