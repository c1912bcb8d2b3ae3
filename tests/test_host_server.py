"""The server's answers, in process: tokens, unknown robots, duplicates, stale and
out-of-order reports, reconnection from hello, silence (stop, then wait or remove)."""

from __future__ import annotations

import asyncio
import json
import socket
from dataclasses import replace

import pytest
from conftest import run_cli
from host_clients import Raw, SimRobot, run, started
from host_support import load_model

from lookahead_dsl.host import read_journal
from lookahead_dsl.host.run import resumed_fleet

HELLO = {"type": "hello", "token": "", "cell": 0, "heading": "south", "last_seq": 0, "moving": False}


def tokens_model():
    return load_model("specs/host_tokens.des")


def test_tokens_unknown_robots_and_second_connections_are_refused(tmp_path):
    async def main():
        task, port = await started(tokens_model(), tmp_path)
        for robot, token, reason in ((9, "", "unknown robot"), (1, "wrong", "bad token"), (2, "", "bad token")):
            c = await Raw.open(port)
            c.send(**dict(HELLO, robot=robot, token=token))
            assert (await c.expect("error"))["reason"] == reason
            assert await c.expect("any") is None  # closed
        good = await Raw.open(port)
        good.send(**dict(HELLO, robot=1, token="r1-7f3a"))
        welcome = await good.expect("welcome")
        assert welcome == {"type": "welcome", "robot": 1, "seq": 0, "cell": 0, "heading": "south", "last_seq": 0}
        twin = await Raw.open(port)
        twin.send(**dict(HELLO, robot=1, token="r1-7f3a"))
        assert (await twin.expect("error"))["reason"] == "robot already connected"
        before = await Raw.open(port)
        before.send(type="done", seq=1, cell=7)
        assert (await before.expect("error"))["reason"] == "hello first"
        task.cancel()

    run(main())


def test_duplicate_stale_and_out_of_order_reports_are_rejected_without_harm(tmp_path):
    async def main():
        task, port = await started(tokens_model(), tmp_path)
        c = await Raw.open(port)
        c.send(**dict(HELLO, robot=1, token="r1-7f3a"))
        await c.expect("welcome")
        await c.expect("resume")
        p = await c.expect("permit")
        assert (p["seq"], p["from"], p["to"], p["dir"]) == (1, 0, 7, "south")
        c.send(type="ack", seq=5)  # never issued
        c.send(type="done", seq=2, cell=6)  # out of order
        c.send(type="done", seq=1, cell=8)  # the wrong cell
        c.send(type="ack", seq=1)
        c.send(type="ack", seq=1)  # duplicate
        c.send(type="done", seq=1, cell=7)
        c.send(type="done", seq=1, cell=7)  # duplicate: never fires twice
        c.send(type="permit", seq=1, event=15, dir="south", **{"from": 0, "to": 7})  # replayed
        c.send(type="fault", seq=1, reason="busy")  # stale
        p2 = await c.expect("permit")
        assert (p2["seq"], p2["from"]) == (2, 7)
        await asyncio.sleep(0.2)
        task.cancel()
        await asyncio.gather(task, return_exceptions=True)  # the server closes its log
        recs = read_journal(tmp_path / "run.jsonl")
        assert [r["seq"] for r in recs if r.kind == "done"] == [1]
        # The first five rejections of a peer are logged one by one, the rest summed up.
        reasons = [r["reason"] for r in recs if r.kind == "rejected"]
        summed = [r for r in recs if r.kind == "rejections"]
        assert len(reasons) == 5 and len(summed) == 1, (reasons, summed)
        assert summed[0]["robot"] == 1 and summed[0]["peer"] == "127.0.0.1"
        assert summed[0]["counts"] == {"message type not for the host": 1, "duplicate fault N": 1}
        assert any("never issued" in r for r in reasons) and any("duplicate done" in r for r in reasons)
        assert any("goes to 7" in r for r in reasons)

    run(main())


def test_reconnecting_robot_resumes_from_its_hello(tmp_path):
    async def main():
        task, port = await started(tokens_model(), tmp_path)
        c = await Raw.open(port)
        c.send(**dict(HELLO, robot=3, token="r3-09be"))
        await c.expect("welcome")
        p = await c.expect("permit")
        c.close()  # the link drops before the robot read the permit
        c = await Raw.open(port)
        c.send(**dict(HELLO, robot=3, token="r3-09be"))
        assert (await c.expect("welcome"))["seq"] == p["seq"]
        again = await c.expect("permit")
        assert again == p  # the same permit, the same seq
        c.send(type="ack", seq=p["seq"])
        c.close()  # the link drops mid-move; the robot finishes the move
        c = await Raw.open(port)
        c.send(**dict(HELLO, robot=3, token="r3-09be", cell=p["to"], last_seq=p["seq"]))
        w = await c.expect("welcome")
        assert (w["seq"], w["last_seq"]) == (p["seq"], 0)
        c.send(type="done", seq=p["seq"], cell=p["to"])
        nxt = await c.expect("permit")
        assert nxt["seq"] == p["seq"] + 1 and nxt["from"] == p["to"]
        ahead = await Raw.open(port)
        c.close()
        await asyncio.sleep(0.1)
        ahead.send(**dict(HELLO, robot=3, token="r3-09be", last_seq=99))
        assert (await ahead.expect("error"))["reason"] == "seq ahead of host"
        task.cancel()

    run(main())


@pytest.mark.parametrize("on_silence", ["wait", "remove"])
def test_a_silent_robot_is_stopped_then_waited_for_or_removed(tmp_path, on_silence):
    model = replace(tokens_model(), robots=tuple(replace(r, token=None) for r in tokens_model().robots))

    async def main():
        task, port = await started(model, tmp_path, on_silence=on_silence)
        c = await Raw.open(port)
        c.send(**dict(HELLO, robot=2))
        await c.expect("welcome")
        p = await c.expect("permit")
        c.send(type="ack", seq=p["seq"])
        assert await c.expect("stop", timeout=3) is not None  # silent for 3 periods
        assert await c.expect("any") is None  # and cut off
        stop = asyncio.Event()
        others = [SimRobot(k, port) for k in (1, 3)]
        jobs = [asyncio.create_task(r.run(stop)) for r in others]
        if on_silence == "wait":
            await asyncio.sleep(1.0)
            c = await Raw.open(port)  # robot 2 comes back, having finished its move
            c.send(**dict(HELLO, robot=2, cell=p["to"], last_seq=p["seq"]))
            await c.expect("welcome")
            c.send(type="done", seq=p["seq"], cell=p["to"])
            robot2 = SimRobot(2, port, cell=p["to"], last_seq=p["seq"], heading=p["dir"])
            c.close()
            jobs.append(asyncio.create_task(robot2.run(stop)))
        result = await asyncio.wait_for(task, 40)
        stop.set()
        await asyncio.gather(*jobs, return_exceptions=True)
        return result, p

    result, p = run(main())
    recs = read_journal(tmp_path / "run.jsonl")
    assert any(r.kind == "silent" and r["robot"] == 2 for r in recs)
    assert result.outcome == "delivered"
    if on_silence == "remove":
        assert result.removed == (2,)
        removed = next(r for r in recs if r.kind == "remove")
        assert removed["cells"] == sorted({p["to"]} - {0})
        assert result.events_fired == 37  # robots 1 and 3: 21 + 16 moves
    else:
        assert result.removed == () and result.events_fired == 53


@pytest.mark.parametrize("guard,code", [("off", 1), ("rescue", 0)])
def test_serve_exits_1_when_the_run_blocks(tmp_path, guard, code):
    """The largest-label policy halts the bare online supervisor; the guard delivers."""
    from host_clients import RobotThread
    from host_support import Server

    server = Server(tmp_path, "--port", "0", "--guard", guard, "--heartbeat", "0.5", spec="specs/host_blocking.des")
    robots = RobotThread([SimRobot(k, server.port) for k in (1, 2, 3)])
    try:
        rc = server.wait(60)
    finally:
        robots.close()
    assert rc == code, server.err.read_text()[-1500:]
    out = server.out.read_text()
    assert out.startswith("listening on 127.0.0.1:")  # loopback unless told otherwise
    if code:
        assert "blocked: robots 1 and 3" in server.err.read_text()
        assert out.splitlines()[-1].startswith("blocked:")
    else:
        assert out.splitlines()[-1].startswith("delivered: 53 events fired")


def test_changes_of_the_spec_happen_during_serve(tmp_path):
    """specs/warehouse_changes.des: a robot arrives at step 20, robot 1 gets a task
    at 30, robot 3 fails at 45, cell 54 is blocked at 50; the robots left in the
    run are delivered."""
    from host_support import load_model

    model = load_model("specs/warehouse_changes.des")
    tokens = {r.id: r.token for r in model.robots}
    tokens.update(
        {c.robot.id: c.robot.token for c in model.changes if c.robot is not None and c.robot.id not in tokens}
    )

    async def main():
        task, port = await started(model, tmp_path, host="127.0.0.1", on_silence="remove")
        stop = asyncio.Event()
        robots = {k: SimRobot(k, port, token=tokens[k] or "") for k in sorted(tokens)}
        jobs = [asyncio.create_task(r.run(stop)) for r in robots.values()]
        result = await asyncio.wait_for(task, 60)
        stop.set()
        await asyncio.gather(*jobs, return_exceptions=True)
        return result, robots

    result, robots = run(main())
    recs = read_journal(tmp_path / "run.jsonl")
    assert result.outcome == "delivered"
    # A change takes effect once its step is reached and the moves under way
    # (at most one per robot) have finished.
    counts = [r["count"] for r in recs if r.kind == "change"]
    assert len(counts) == 4 and counts == sorted(counts)
    assert all(step <= n < step + len(tokens) for step, n in zip((20, 30, 45, 50), counts)), counts
    assert result.removed == (3,)  # it failed
    assert robots[4].moves and robots[4].delivered  # the late robot did its task
    first4 = next(r for r in recs if r.kind == "permit" and r["robot"] == 4)
    assert sum(r.kind == "done" for r in recs[: recs.index(first4)]) >= 20
    after_block = recs[[i for i, r in enumerate(recs) if r.kind == "change"][-1] :]
    assert not any(r.kind == "permit" and r["to"] == 54 for r in after_block)
    # --resume's checks accept every record of the run (changes, faults, removals included)
    again = resumed_fleet(model, str(tmp_path / "run.jsonl"))
    assert again.ended == "delivered" and again.fleet.fired == result.events_fired
    assert sorted(r for r, s in again.fleet.slots.items() if s.status == "removed") == [3]


@pytest.mark.parametrize("which", ["--port", "--view-port"])
def test_a_port_in_use_is_a_usage_error_that_keeps_the_old_log(tmp_path, which):
    """Both ports are bound before the log is made: a failed start leaves the
    log of an earlier run as it was, and says which port was taken."""
    log = tmp_path / "run.jsonl"
    log.write_text('{"kind": "start"}\n')
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        other = [] if which == "--port" else ["--port", "0"]
        out = run_cli("serve", "specs/paper_case_study.des", which, str(port), *other, "--log", str(log), timeout=60)
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr and f"127.0.0.1', {port}" in out.stderr
    assert ("the live view" in out.stderr) == (which == "--view-port")
    assert log.read_text() == '{"kind": "start"}\n'


CORRIDOR = """warehouse { grid 1 x 16 }
robot 1 { start 1  goal 16 }
robot 2 { start 16  goal 1 }
mutex cells except waiting delivery
lookahead 3 optimistic window guard rescue
"""


def test_a_robot_sent_permits_gets_no_heartbeats_and_a_waiting_one_does(tmp_path):
    """Heartbeat 1 s; the robots meet head on in a corridor one cell wide, so
    one drives it end to end (17 moves of 0.2 s, over three periods) while
    the other waits outside, told nothing.  The one sent permits hears no
    heartbeat in that time (the server would have to stall for most of a
    period between two of its permits to send one); the waiting one hears
    them (and beats itself)."""
    from lookahead_dsl.api import load_text

    period = 1.0
    model = load_text(CORRIDOR, str(tmp_path / "corridor.des"))
    heard: dict[int, list[tuple[float, str]]] = {1: [], 2: []}
    finished: dict[int, float] = {}

    async def robot(rid: int, port: int, first_move: asyncio.Event) -> None:
        loop = asyncio.get_running_loop()
        c = await Raw.open(port)
        c.send(**dict(HELLO, robot=rid))
        last_sent = loop.time()
        while True:
            try:
                line = await asyncio.wait_for(c.reader.readline(), period / 3)
            except TimeoutError:
                if loop.time() - last_sent > period / 2:
                    c.send(type="heartbeat")
                    last_sent = loop.time()
                continue
            if not line:
                break
            msg = json.loads(line)
            heard[rid].append((loop.time(), msg["type"]))
            if msg["type"] == "permit":
                first_move.set()
                c.send(type="ack", seq=msg["seq"])
                await asyncio.sleep(0.2)
                c.send(type="done", seq=msg["seq"], cell=msg["to"])
                last_sent = loop.time()
                if msg["to"] == model.warehouse.delivery_cell:
                    finished[rid] = loop.time()
                    if len(finished) == 2:
                        break
        c.close()

    async def main():
        task, port = await started(model, tmp_path, heartbeat=period)
        first = asyncio.Event()
        one = asyncio.create_task(robot(1, port, first))
        await asyncio.sleep(0.05)
        two = asyncio.create_task(robot(2, port, first))
        await asyncio.wait_for(asyncio.gather(one, two), 30)
        task.cancel()
        await asyncio.gather(task, return_exceptions=True)

    run(main())
    assert len(finished) == 2
    mover = min(finished, key=finished.__getitem__)
    waiter = 3 - mover
    permits = [t for t, k in heard[mover] if k == "permit"]
    start, end = permits[0], finished[mover]
    assert end - start > 3 * period and len(permits) == 17  # in, 15 moves, out
    assert [k for t, k in heard[mover] if start <= t <= end and k == "heartbeat"] == []
    assert not any(k == "permit" for t, k in heard[waiter] if t <= end)
    assert len([k for t, k in heard[waiter] if start <= t <= end and k == "heartbeat"]) >= 2
