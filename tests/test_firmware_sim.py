"""The generated programs, unchanged, drive a simulated robot (fake pybricks)
on permits from a scripted host over loopback (docs/protocol.md)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from lookahead_dsl.codegen import generate_firmware
from lookahead_dsl.semantics.model import OPPOSITE, Calibration, Host, Layout, Model, Robot, Task, Warehouse
from tests.firmware_sim import (
    HEADING_DEG,
    Script,
    ScriptedHost,
    cell_xy,
    check_trace,
    read_trace,
    start_robot,
    stop_robot,
)
from tests.firmware_support import case_study_model, route

SPEEDUP = 25.0
BT_ADDRESS = "00:17:E9:00:00:01"  # the fake brick reaches its host over loopback whatever the address
# Long heartbeats, so that a busy machine never looks like a silent link.
QUIET = Host(heartbeat=10.0)


def run(model: Model, robot_id: int, script: Script, tmp: Path, world=None, transport=None, wait_s=60.0, token=None):
    """Generate the robot's program, run it against a scripted host; returns
    (host, trace records, stderr)."""
    robot = model.robot(robot_id)
    host = ScriptedHost(script, mailbox=transport == "bluetooth")
    try:
        address = BT_ADDRESS if transport == "bluetooth" else None
        generate_firmware(model, tmp / "fw", transport=transport, host=address, port=host.port, token=token)
        wh, task, layout = model.warehouse, robot.tasks[0], model.layout
        x, y = cell_xy(wh, task, wh.waiting, layout.cell_mm, layout.parking_side, layout.delivery_side)
        heading = HEADING_DEG[OPPOSITE[layout.parking_side]]
        cfg = {
            "x": x,
            "y": y,
            "heading": heading,
            "speedup": SPEEDUP,
            "cell_mm": model.layout.cell_mm,
            "bt_port": host.port,
            "sensor_offset": robot.calibration.sensor_offset,
        }
        cfg.update(world or {})
        trace = tmp / "trace.jsonl"
        host.trace = trace
        proc = start_robot(tmp / "fw" / f"robot{robot_id}" / "main.py", cfg, trace)
        host.finished.wait(wait_s)
        _, err = stop_robot(proc)
    finally:
        host.close()
    return host, read_trace(trace), err


def dones(host) -> list[tuple[int, int]]:
    return sorted((seq, msg["cell"]) for seq, msg in host.done.items())


@pytest.mark.parametrize("robot_id", [1, 2, 3])
def test_case_study_robot_follows_its_route_and_reports_every_move(robot_id, tmp_path):
    model = replace(case_study_model(), host=QUIET)
    task = model.robot(robot_id).tasks[0]
    moves = route(model.warehouse, task)
    host, trace, err = run(model, robot_id, Script(robot=robot_id, moves=moves), tmp_path)
    assert host.finished.is_set(), err[-2000:]
    assert dones(host) == [(i + 1, b) for i, (_, b, _) in enumerate(moves)]
    assert [m["seq"] for m in host.received if m["type"] == "ack"] == list(range(1, len(moves) + 1))
    assert host.hellos == [
        {"type": "hello", "robot": robot_id, "token": "", "cell": 0, "heading": "south", "last_seq": 0, "moving": False}
    ]
    worst = check_trace(trace, model.warehouse, task, moves)
    assert worst["mm"] < 20 and worst["deg"] < 8
    # The pickup and drop hooks ran on the item and the delivery spot.
    beeps = [(r["frequency"], r["x"], r["y"]) for r in trace if r["kind"] == "beep"]
    item = cell_xy(model.warehouse, task, task.item, 300.0)
    spot = cell_xy(model.warehouse, task, model.warehouse.delivery_cell, 300.0)
    assert [b[0] for b in beeps] == [880, 440]
    assert abs(beeps[0][1] - item[0]) + abs(beeps[0][2] - item[1]) < 25
    assert abs(beeps[1][1] - spot[0]) + abs(beeps[1][2] - spot[1]) < 25


def test_link_loss_mid_move_stops_at_the_next_intersection_then_resumes(tmp_path):
    model = replace(case_study_model(), host=QUIET)
    task = model.robot(1).tasks[0]
    moves = route(model.warehouse, task)[:6]
    script = Script(robot=1, moves=moves, drop_after_ack={3})
    host, trace, err = run(model, 1, script, tmp_path)
    assert host.finished.is_set(), err[-2000:]
    assert host.connections == 2
    _, to3, dir3 = moves[2]
    # It finished the move it held, stopped there, and said so on reconnecting.
    assert host.hellos[1] == {
        "type": "hello",
        "robot": 1,
        "token": "",
        "cell": to3,
        "heading": dir3,
        "last_seq": 3,
        "moving": False,
    }
    assert host.trace_at_hello[1]["kind"] == "rest"
    x, y = cell_xy(model.warehouse, task, to3, 300.0)
    assert abs(host.trace_at_hello[1]["x"] - x) + abs(host.trace_at_hello[1]["y"] - y) < 20
    # The lost done arrived after the welcome, once; no move was repeated.
    assert host.done_count == {seq: 1 for seq in range(1, len(moves) + 1)}
    assert dones(host) == [(i + 1, b) for i, (_, b, _) in enumerate(moves)]
    check_trace(trace, model.warehouse, task, moves)


def test_repeated_permits_are_answered_again_never_run_again(tmp_path):
    model = replace(case_study_model(), host=QUIET)
    task = model.robot(1).tasks[0]
    moves = route(model.warehouse, task)[:4]
    script = Script(robot=1, moves=moves, duplicate_after_ack={2}, duplicate_after_done={3})
    host, trace, err = run(model, 1, script, tmp_path)
    assert host.finished.is_set(), err[-2000:]
    acks = [m["seq"] for m in host.received if m["type"] == "ack"]
    assert acks == [1, 2, 2, 3, 3, 4]
    assert host.done_count == {1: 1, 2: 1, 3: 2, 4: 1}
    check_trace(trace, model.warehouse, task, moves)


def test_a_reversal_turns_round_in_place_and_bad_permits_are_refused(tmp_path):
    model = replace(case_study_model(), host=QUIET)
    task = model.robot(1).tasks[0]
    moves = route(model.warehouse, task)[:2] + [(17, 7, "north"), (7, 6, "west")]
    at = 6
    extra = [
        {"type": "permit", "event": 13, "dir": "east", "from": at + 1, "to": at + 2},
        {"type": "permit", "event": 13, "dir": "up", "from": at, "to": at + 1},
    ]
    host, trace, err = run(model, 1, Script(robot=1, moves=moves, finally_send=extra), tmp_path)
    assert host.finished.is_set(), err[-2000:]
    assert dones(host) == [(i + 1, b) for i, (_, b, _) in enumerate(moves)]
    assert [(f["seq"], f["reason"]) for f in host.faults] == [(5, "wrong cell"), (6, "bad permit")]
    check_trace(trace, model.warehouse, task, moves)  # never backwards, only on intersections
    turns = [r for r in trace if r["kind"] == "turn"]
    assert [r["w"] > 0 for r in turns] == [True, True, False]  # round (2 x right), then left


def test_a_restarted_program_takes_the_hosts_record_from_welcome(tmp_path):
    """Restarted at cell 17 (put there, facing south) after permit 2's done."""
    model = replace(case_study_model(), host=QUIET)
    task = model.robot(1).tasks[0]
    moves = route(model.warehouse, task)[2:5]  # 17 -> 27 -> 26 -> 25
    record = {"cell": 17, "heading": "south", "last_seq": 2}
    x, y = cell_xy(model.warehouse, task, 17, 300.0)
    host, trace, err = run(
        model, 1, Script(robot=1, moves=moves, record=record), tmp_path, world={"x": x, "y": y, "heading": 180.0}
    )
    assert host.finished.is_set(), err[-2000:]
    assert host.hellos[0]["last_seq"] == 0 and host.hellos[0]["cell"] == 0
    assert host.done[2] == {"type": "done", "seq": 2, "cell": 17}  # the re-sent done, from the record
    assert dones(host) == [(2, 17)] + [(i + 3, b) for i, (_, b, _) in enumerate(moves)]
    check_trace(trace, model.warehouse, task, moves)  # from 17 on, nothing repeated


def test_a_bad_token_is_refused_and_the_robot_stays_parked(tmp_path):
    model = replace(case_study_model(), host=QUIET)
    moves = route(model.warehouse, model.robot(1).tasks[0])[:2]
    host, trace, _ = run(model, 1, Script(robot=1, moves=moves, token="right"), tmp_path, wait_s=0.6, token="wrong")
    assert host.hellos and all(h["token"] == "wrong" for h in host.hellos)
    assert not host.done and host.issued == 0
    assert not [r for r in trace if r["kind"] in ("drive", "turn")]


def test_bluetooth_mailboxes_carry_the_same_conversation(tmp_path):
    model = replace(case_study_model(), host=QUIET)
    task = model.robot(3).tasks[0]
    moves = route(model.warehouse, task)[:4]
    host, trace, err = run(model, 3, Script(robot=3, moves=moves), tmp_path, transport="bluetooth")
    assert host.finished.is_set(), err[-2000:]
    assert host.errors == []
    assert dones(host) == [(i + 1, b) for i, (_, b, _) in enumerate(moves)]
    counters = [m["n"] for m in host.received]
    assert counters == list(range(1, len(counters) + 1))
    check_trace(trace, model.warehouse, task, moves)


# -- sweep over calibration values ----------------------------------------------------
SWEEP_GRID = Warehouse(rows=4, cols=4, waiting=0, delivery=17)
SWEEP_TASK = Task(start=2, item=7, goal=15)
# Every kind of turn: straight, left, right, right, left.
SWEEP_MOVES = [
    (0, 2, "south"),
    (2, 6, "south"),
    (6, 7, "east"),
    (7, 8, "east"),
    (8, 12, "south"),
    (12, 11, "west"),
    (11, 15, "south"),
    (15, 17, "south"),
]
# Values inside the ranges that work, each varied alone from the defaults
# (speed 150 mm/s, turn 90 deg/s, kp 1.2, exact wheels and axle, lines 20 mm,
# sensors 40 mm apart); the ranges are in docs/firmware.md.
SWEEP = [
    *[({"drive_speed": v}, {}) for v in (40, 400, 700)],
    *[({"turn_rate": v}, {}) for v in (30, 360)],
    *[({"kp": v}, {}) for v in (0.3, 8.0)],
    *[({}, {"wheel_scale": v}) for v in (0.8, 1.25)],
    *[({}, {"axle_scale": v}) for v in (0.7, 1.4)],
    *[({}, {"line_width": v}) for v in (8, 36)],
    *[({}, {"sensor_spacing": v}) for v in (28, 56)],
    ({}, {"motor_lag_ms": 100}),
    ({}, {"noise": 8, "seed": 1}),
    (
        {"drive_speed": 250, "turn_rate": 180},
        {"wheel_scale": 1.1, "axle_scale": 0.85, "line_width": 12, "motor_lag_ms": 30, "noise": 3},
    ),
]


@pytest.mark.parametrize("calibration, world", SWEEP, ids=lambda v: ",".join(f"{k}={x}" for k, x in v.items()) or "-")
def test_sweep_over_calibration_values_still_reaches_every_intersection(calibration, world, tmp_path):
    robot = Robot(id=1, tasks=(SWEEP_TASK,), calibration=Calibration(**calibration))
    model = Model(file="sweep.des", warehouse=SWEEP_GRID, robots=(robot,), host=QUIET, layout=Layout())
    host, trace, err = run(
        model, 1, Script(robot=1, moves=SWEEP_MOVES), tmp_path, world=dict(world, speedup=60.0), wait_s=40
    )
    assert host.finished.is_set(), err[-2000:]
    assert dones(host) == [(i + 1, b) for i, (_, b, _) in enumerate(SWEEP_MOVES)]
    check_trace(trace, SWEEP_GRID, SWEEP_TASK, SWEEP_MOVES, tol_mm=25, tol_deg=10)


def test_other_parking_and_delivery_sides(tmp_path):
    """Parked west of the start (facing east), delivering east of the goal."""
    layout = Layout(parking_side="west", delivery_side="east")
    task = Task(start=5, item=10, goal=12)
    wh = Warehouse(rows=3, cols=4, waiting=0, delivery=13)
    model = Model(file="sides.des", warehouse=wh, robots=(Robot(id=2, tasks=(task,)),), host=QUIET, layout=layout)
    moves = [(0, 5, "east"), (5, 6, "east"), (6, 10, "south"), (10, 11, "east"), (11, 12, "east"), (12, 13, "east")]
    host, trace, err = run(model, 2, Script(robot=2, moves=moves), tmp_path, world={"speedup": 60.0})
    assert host.finished.is_set(), err[-2000:]
    assert host.hellos[0]["heading"] == "east"
    assert dones(host) == [(i + 1, b) for i, (_, b, _) in enumerate(moves)]
    check_trace(trace, wh, task, moves, parking="west", delivery="east")
