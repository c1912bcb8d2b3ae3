"""End to end: the generated programs for the case study, each in its own process
under the fake pybricks, complete the run against `lookahead serve` over loopback;
and the same through faults (a robot killed mid-move, the server killed)."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest
from host_support import (
    SERVER_HEARTBEAT,
    Server,
    check_log,
    fakes_dir,
    firmware,
    load_model,
    read_log,
    robot_pose,
    start_fake_robot,
    stop_all,
)

from lookahead_dsl.codegen import generate_firmware  # noqa: F401  (the firmware stage is present)

ROBOTS = (1, 2, 3)


def _start_robots(model, tmp: Path, fw: Path, poses=None):
    fakes_dir()
    procs = {}
    for k in ROBOTS:
        pose = (poses or {}).get(k) or robot_pose(model, k, 0, "south")
        procs[k] = start_fake_robot(fw / f"robot{k}" / "main.py", pose, tmp / f"trace{k}.jsonl")
    return procs


def _serve(tmp: Path, *extra: str, name: str = "serve") -> Server:
    return Server(tmp, "--log", str(tmp / "run.jsonl"), "--heartbeat", str(SERVER_HEARTBEAT), *extra, name=name)


def _wait_for(pred, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        got = pred()
        if got:
            return got
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


def _last_rest(trace: Path) -> dict:
    import json

    rests = [json.loads(x) for x in trace.read_text().splitlines() if '"rest"' in x]
    return rests[-1]


def _assert_delivered(model, tmp: Path, records) -> dict:
    figures = check_log(records, model)
    assert figures["outcome"] == "delivered"
    assert figures["delivered"] == list(ROBOTS)
    for k in ROBOTS:  # the simulated robot really stands on its delivery spot
        rest, want = _last_rest(tmp / f"trace{k}.jsonl"), robot_pose(model, k, 71, "south")
        assert math.dist((rest["x"], rest["y"]), (want["x"], want["y"])) < 25, (k, rest)
    return figures


def test_case_study_completes_with_generated_programs(tmp_path):
    model = load_model()
    server = _serve(tmp_path, "--port", "0")
    fw = firmware(model, tmp_path / "fw", server.port)
    t0 = time.monotonic()
    procs = _start_robots(model, tmp_path, fw)
    try:
        rc = server.wait(120)
    finally:
        stop_all(procs.values())
    seconds = time.monotonic() - t0
    assert rc == 0, server.err.read_text()[-2000:]
    records = read_log(tmp_path / "run.jsonl")
    figures = _assert_delivered(model, tmp_path, records)
    assert len(figures["fired"]) == 53  # every robot's shortest route: 21 + 16 + 16 moves
    assert figures["most_moving"] >= 2  # robots did move at once
    out = server.out.read_text()
    assert out.count("\npermit ") == 53 and out.count("\ndone ") == 53
    print(f"\nend-to-end: 53 events in {seconds:.1f} s, up to {figures['most_moving']} robots moving at once")


def _outstanding_acked(log: Path, rid: int):
    """The seq of robot ``rid``'s permit that is acknowledged but not done, if any."""
    acked, done = set(), set()
    for rec in read_log(log):
        if rec.get("robot") == rid and rec.kind == "ack":
            acked.add(rec["seq"])
        if rec.get("robot") == rid and rec.kind == "done":
            done.add(rec["seq"])
    pending = acked - done
    return max(pending) if pending and len(done) >= 3 else None


def _host_record(log: Path, rid: int) -> tuple[int, str]:
    """(cell, heading) of ``rid`` after its last done, per the log."""
    permits = {r["seq"]: r for r in read_log(log) if r.kind == "permit" and r["robot"] == rid}
    dones = [r for r in read_log(log) if r.kind == "done" and r["robot"] == rid]
    if not dones:
        return 0, "south"
    last = dones[-1]
    return last["cell"], permits[last["seq"]]["dir"]


def test_robot_killed_mid_move_and_restarted(tmp_path):
    model = load_model()
    log = tmp_path / "run.jsonl"
    server = _serve(tmp_path, "--port", "0")
    fw = firmware(model, tmp_path / "fw", server.port)
    procs = _start_robots(model, tmp_path, fw)
    try:
        seq = _wait_for(lambda: _outstanding_acked(log, 2), 60, "robot 2 mid-move")
        procs[2].kill()
        procs[2].wait()
        # The operator puts the robot back where the host last saw it stand.
        _wait_for(
            lambda: any(r.kind == "silent" and r["robot"] == 2 for r in read_log(log)),
            20,
            "the server to notice the silence",
        )
        cell, heading = _host_record(log, 2)
        procs[2] = start_fake_robot(
            fw / "robot2" / "main.py", robot_pose(model, 2, cell, heading), tmp_path / "trace2.jsonl"
        )
        rc = server.wait(120)
    finally:
        stop_all(procs.values())
    assert rc == 0, server.err.read_text()[-2000:]
    records = read_log(log)
    figures = _assert_delivered(model, tmp_path, records)
    assert len(figures["fired"]) == 53
    permits = [r for r in records if r.kind == "permit" and r["robot"] == 2 and r["seq"] == seq]
    assert len(permits) == 1  # the interrupted move kept its seq: re-sent, never re-issued
    print(f"\nrobot 2 killed during seq {seq}, restarted at {cell} facing {heading}; delivered")


def test_server_killed_mid_run_and_resumed(tmp_path):
    model = load_model()
    log = tmp_path / "run.jsonl"
    server = _serve(tmp_path, "--port", "0")
    port = server.port
    fw = firmware(model, tmp_path / "fw", port)
    procs = _start_robots(model, tmp_path, fw)
    try:
        _wait_for(lambda: sum(r.kind == "done" for r in read_log(log)) >= 20, 60, "20 events")
        server.kill()
        before = read_log(log)
        fired_before = sum(r.kind == "done" for r in before)
        time.sleep(0.5)
        resumed = Server(
            tmp_path, "--resume", str(log), "--port", str(port), "--heartbeat", str(SERVER_HEARTBEAT), name="resumed"
        )
        rc = resumed.wait(120)
    finally:
        stop_all(procs.values())
    assert rc == 0, resumed.err.read_text()[-2000:]
    records = read_log(log)
    assert records[: len(before)] == before  # the log is only appended to
    figures = _assert_delivered(model, tmp_path, records)
    assert len(figures["fired"]) == 53  # nothing repeated, nothing lost
    print(f"\nserver killed after {fired_before} events, resumed, 53 delivered")


@pytest.mark.parametrize("transport", ["mailbox-tcp"])
def test_case_study_over_mailbox_frames(tmp_path, transport):
    """The Bluetooth transport's framing, with TCP standing in for RFCOMM."""
    model = load_model()
    server = _serve(tmp_path, "--port", "0", "--transport", transport)
    fw = firmware(model, tmp_path / "fw", server.port, transport="bluetooth")
    fakes_dir()
    procs = [
        start_fake_robot(
            fw / f"robot{k}" / "main.py",
            robot_pose(model, k, 0, "south"),
            tmp_path / f"trace{k}.jsonl",
            bt_port=server.port,
        )
        for k in ROBOTS
    ]
    try:
        rc = server.wait(150)
    finally:
        stop_all(procs)
    assert rc == 0, server.err.read_text()[-2000:]
    _assert_delivered(model, tmp_path, read_log(tmp_path / "run.jsonl"))
