"""During a run, 2,000 malformed or hostile messages from other clients, each on
its own connection (random bytes, wrong tokens, unknown robots, replayed
permits and reports, mistyped fields) and four lines of 3 MB.  The robots
hold still after three moves each until the flood is over, so the flood is
during the run however fast the machine is; every hostile connection is let
finish however slow it is.  The run completes with nothing lost, every
rejection is accounted for in the log (the first five of the flooding peer
one by one, the rest in summaries with counts by reason), and the server's
memory stays bounded (its RSS before and after).

The flood's throughput is measured by benchmarks/attacks.py, not here."""

from __future__ import annotations

import json
import random
import threading

from host_attacks import PeakRss, hostile_payloads, in_threads, rss_kib, send_big, send_each
from host_clients import RobotThread, SimRobot
from host_support import Server, check_log, load_model, read_log

SPEC = "specs/host_tokens.des"
TOKENS = {1: "r1-7f3a", 2: "r2-c41d", 3: "r3-09be"}
HOSTILE = 2_000
BIG_LINES = 4  # of 3 MB each
THREADS = 4
HOLD = 3  # moves each robot makes before the flood is over


def test_hostile_flood_during_a_run(tmp_path):
    model = load_model(SPEC)
    log = tmp_path / "run.jsonl"
    server = Server(tmp_path, "--port", "0", "--log", str(log), "--heartbeat", "1.0", spec=SPEC)
    release = threading.Event()
    robots = RobotThread([SimRobot(k, server.port, token=TOKENS[k], hold=HOLD, release=release) for k in (1, 2, 3)])
    try:
        held = lambda: sum(r.kind == "done" for r in read_log(log)) == 3 * HOLD  # noqa: E731
        while not held():
            assert server.proc.poll() is None, server.err.read_text()[-2000:]
            threading.Event().wait(0.05)
        before = rss_kib(server.proc.pid)
        replay = [
            json.dumps(
                {
                    "type": "permit",
                    "seq": r["seq"],
                    "event": r["event"],
                    "dir": r["dir"],
                    "from": r["from"],
                    "to": r["to"],
                }
            ).encode()
            for r in read_log(log)
            if r.kind == "permit"
        ]
        payloads = hostile_payloads(random.Random(7), HOSTILE, replay)
        answers: list[bytes] = []
        big: list[int] = []
        rss = PeakRss(server.proc.pid)
        in_threads(
            [lambda i=i: send_each(server.port, payloads[i::THREADS], answers) for i in range(THREADS)]
            + [lambda: send_big(server.port, 3 * 2**20, big) for _ in range(BIG_LINES)]
        )
        peak, after = rss.stop(), rss_kib(server.proc.pid)
        during = sum(r.kind == "done" for r in read_log(log))
        release.set()
        rc = server.wait(300)
    finally:
        robots.close()
        server.kill()
    assert rc == 0, server.err.read_text()[-2000:]
    records = read_log(log)
    figures = check_log(records, model)
    assert figures["outcome"] == "delivered" and figures["delivered"] == [1, 2, 3]
    assert len(figures["fired"]) == 53  # nothing lost, nothing fired twice
    assert during == 3 * HOLD  # the flood was during the run
    assert len(answers) == HOSTILE and len(big) == BIG_LINES  # every connection finished
    assert sum(a.startswith(b'{"type": "error"') for a in answers) >= HOSTILE - 10
    # Every rejection is in the log: the first five of 127.0.0.1 one by one, the rest summed up.
    alone = [r for r in records if r.kind == "rejected" and r["robot"] is None]
    summed = [r for r in records if r.kind == "rejections" and r["robot"] is None]
    assert len(alone) == 5 and all(r["peer"].startswith("127.0.0.1:") for r in alone)
    assert len(alone) + sum(sum(r["counts"].values()) for r in summed) == HOSTILE + BIG_LINES
    reasons = set().union(*(r["counts"] for r in summed))
    assert {"not JSON", "bad token", "unknown robot", "hello first", "line too long"} <= reasons, reasons
    growth = (max(peak, after or 0) - before) / 1024
    assert growth < 16, f"RSS grew by {growth:.1f} MiB"
    print(
        f"\n{HOSTILE} hostile messages and {BIG_LINES} x 3 MB lines; {len(alone)} rejections logged "
        f"alone, {len(summed)} summaries; server RSS {before} KiB before, peak {peak} KiB, "
        f"after {after} KiB; run delivered with 53 events"
    )
