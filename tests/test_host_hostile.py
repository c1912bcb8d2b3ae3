"""During a run, 10,000 malformed or hostile messages from other clients: random
bytes, lines of several MB, wrong tokens, unknown robots, replayed permits and
reports.  The run completes, nothing is lost, and the server's memory stays
bounded (its RSS before and after the flood)."""

from __future__ import annotations

import json
import os
import random
import socket
import threading
import time

from host_support import (
    SERVER_HEARTBEAT, Server, check_log, firmware, load_model, read_log, robot_pose,
    start_fake_robot, stop_all,
)

SPEC = "specs/host_tokens.des"
HOSTILE = 10_000
BIG_LINES = 12  # of several MB each
THREADS = 4


def rss_kib(pid: int) -> int:
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError("no VmRSS")


def hostile_payloads(rng: random.Random, count: int, replay: list[bytes]) -> list[bytes]:
    """``count`` messages, each for its own connection."""
    hello = {"type": "hello", "robot": 1, "token": "", "cell": 0, "heading": "south",
             "last_seq": 0, "moving": False}
    kinds = []
    for i in range(count):
        k = i % 8
        if k == 0:
            kinds.append(bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 300))) + b"\n")
        elif k == 1:
            kinds.append(json.dumps(dict(hello, robot=rng.randint(1, 3), token="x" * rng.randint(0, 9))).encode() + b"\n")
        elif k == 2:
            kinds.append(json.dumps(dict(hello, robot=rng.choice([0, 4, 99, -1]))).encode() + b"\n")
        elif k == 3:
            kinds.append(rng.choice(replay) + b"\n")  # a host permit, replayed at the host
        elif k == 4:
            kinds.append(json.dumps({"type": "done", "seq": rng.randint(1, 30), "cell": 71}).encode() + b"\n")
        elif k == 5:
            kinds.append(json.dumps(dict(hello, robot=str(rng.randint(1, 3)), moving="no")).encode() + b"\n")
        elif k == 6:
            kinds.append(b"[1, 2, 3]\n" if rng.random() < 0.5 else b'{"no": "type"}\n')
        else:
            kinds.append(b'{"type": "hello", "robot": 1' + b" " * rng.randint(0, 100) + b"\n")
    return kinds


def flood(port: int, payloads: list[bytes], sent: list[int]) -> None:
    for data in payloads:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
                s.sendall(data)
                s.shutdown(socket.SHUT_WR)
                while s.recv(4096):
                    pass
            sent.append(1)
        except OSError:
            sent.append(0)


def big_line(port: int, size: int, sent: list[int]) -> None:
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
            chunk = b"A" * 65536
            for _ in range(size // len(chunk)):
                s.sendall(chunk)
        sent.append(1)
    except OSError:  # the server cut us off after 4 KiB: as it should
        sent.append(1)


def test_hostile_flood_during_a_run(tmp_path):
    model = load_model(SPEC)
    log = tmp_path / "run.jsonl"
    server = Server(tmp_path, "--port", "0", "--log", str(log), "--heartbeat", str(SERVER_HEARTBEAT),
                    spec=SPEC)
    fw = firmware(model, tmp_path / "fw", server.port)
    procs = [start_fake_robot(fw / f"robot{k}" / "main.py", robot_pose(model, k, 0, "south"),
                              tmp_path / f"trace{k}.jsonl") for k in (1, 2, 3)]
    try:
        deadline = time.monotonic() + 30
        while sum(r.kind == "done" for r in read_log(log)) < 3 and time.monotonic() < deadline:
            time.sleep(0.05)
        before = rss_kib(server.proc.pid)
        replay = [json.dumps({"type": "permit", "seq": r["seq"], "event": r["event"], "dir": r["dir"],
                              "from": r["from"], "to": r["to"]}).encode()
                  for r in read_log(log) if r.kind == "permit"]
        rng = random.Random(7)
        payloads = hostile_payloads(rng, HOSTILE - BIG_LINES, replay)
        sent: list[int] = []
        threads = [threading.Thread(target=flood, args=(server.port, payloads[i::THREADS], sent))
                   for i in range(THREADS)]
        threads += [threading.Thread(target=big_line, args=(server.port, 3 * 2**20, sent))
                    for _ in range(BIG_LINES)]
        t0 = time.monotonic()
        for t in threads:
            t.start()
        peak = before
        while any(t.is_alive() for t in threads):
            peak = max(peak, rss_kib(server.proc.pid))
            time.sleep(0.05)
        flood_s = time.monotonic() - t0
        after = rss_kib(server.proc.pid) if server.proc.poll() is None else None
        done_during = sum(r.kind == "done" for r in read_log(log))
        rc = server.wait(120)
    finally:
        stop_all(procs)
    assert rc == 0, server.err.read_text()[-2000:]
    records = read_log(log)
    figures = check_log(records, model)
    assert figures["outcome"] == "delivered" and figures["delivered"] == [1, 2, 3]
    assert len(figures["fired"]) == 53  # nothing lost, nothing fired twice
    rejected = [r for r in records if r.kind == "rejected"]
    assert sum(sent) == HOSTILE
    assert len(rejected) >= HOSTILE * 0.99, len(rejected)
    assert done_during < 53, "the flood ended after the run: it was not during the run"
    growth = (max(peak, after or 0) - before) / 1024
    assert growth < 16, f"RSS grew by {growth:.1f} MiB"
    reasons = sorted({r["reason"].split(":")[0] for r in rejected})
    print(f"\n{HOSTILE} hostile messages in {flood_s:.1f} s, {len(rejected)} rejected "
          f"({', '.join(reasons[:8])}, ...); server RSS {before} KiB before, peak {peak} KiB, "
          f"after {after} KiB; run delivered with 53 events")
