"""The host attacked on loopback: each failure found in review, with a test that
failed before its fix, and the attacks that held before still held.

1. connections that never say hello (64 of them, with heartbeats) do not keep
   the robots out; a robot whose link died replaces its stale session, a live
   claim is still refused; the connection limit follows the fleet; a spec
   without tokens is warned about;
2. a full disk (RLIMIT_FSIZE, or an injected writer) stops the run with a
   diagnostic naming the log, writes nothing more, and the log resumes;
   garbage lines are summed up per peer, not logged one by one;
3. a lone surrogate or terminal escapes from a client neither end the run nor
   reach the terminal raw; an unknown fault reason fails the robot;
4. (the log: tests/test_host_log.py) SIGKILL and --resume, again and again,
   fire every event exactly once;
5. nested JSON gets an error reply; a flood of the live view does not take the
   robots' file descriptors (and the view still answers only its two pages); a robot that never comes back after --resume
   falls silent; tokens are compared in constant time.

Every attack is bounded by a count; time limits only stop a test that hangs."""

from __future__ import annotations

import asyncio
import errno
import os
import resource
import shutil
import signal
import socket
import threading
import time
from pathlib import Path

from conftest import ROOT, check_golden, run_cli
from host_attacks import VIEW_REQUESTS, Holders, ask_view, send_each, view_flood
from host_clients import Raw, RobotThread, SimRobot, run, started
from host_support import Server, check_log, load_model, read_log

from lookahead_dsl.host import Fleet, PermitServer, ServerOptions
from lookahead_dsl.host.journal import Journal, read_journal
from lookahead_dsl.host.mailbox import encode_frame, encode_text
from lookahead_dsl.host.run import resumed_fleet, start_record
from lookahead_dsl.host.view import LiveView

TOKENS_SPEC = "specs/host_tokens.des"
TOKENS = {1: "r1-7f3a", 2: "r2-c41d", 3: "r3-09be"}
HELLO = {"type": "hello", "token": "", "cell": 0, "heading": "south", "last_seq": 0, "moving": False}


def tokens_model():
    return load_model(TOKENS_SPEC)


def sim_robots(port: int, **kw) -> list[SimRobot]:
    return [SimRobot(k, port, token=TOKENS[k], **kw) for k in (1, 2, 3)]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(pred, what: str, timeout: float = 120.0):
    """Poll ``pred`` until it holds (the timeout only stops a test that hangs)."""
    deadline = time.monotonic() + timeout
    while not (got := pred()):
        assert time.monotonic() < deadline, f"gave up waiting for {what}"
        time.sleep(0.05)
    return got


def count(records, kind: str, **fields) -> int:
    return sum(r.kind == kind and all(r.get(k) == v for k, v in fields.items()) for r in records)


def anonymous_rejections(records) -> int:
    """Rejections of connections without a hello: logged one by one, or summed up."""
    alone = count(records, "rejected", robot=None)
    summed = sum(sum(r["counts"].values()) for r in records if r.kind == "rejections" and r["robot"] is None)
    return alone + summed


def delivered_exactly_once(log: Path, model) -> list:
    records = read_log(log)  # verified: every line, its index and its hash
    figures = check_log(records, model)
    assert figures["outcome"] == "delivered" and figures["delivered"] == [1, 2, 3]
    assert len(figures["fired"]) == 53  # nothing lost, nothing fired twice
    return records


# -- 1. connections without a hello ----------------------------------------------------


def test_connections_that_never_say_hello_cannot_keep_the_robots_out(tmp_path):
    """80 connections (more than the 3 + 64 places) that send heartbeats and never
    a hello, each opened again as soon as it is closed, while the robots run."""
    log = tmp_path / "run.jsonl"
    server = Server(tmp_path, "--port", "0", "--log", str(log), "--heartbeat", "0.5", spec=TOKENS_SPEC)
    holders = Holders(server.port, 80, heartbeat=True)
    try:
        wait_until(lambda: holders.opened >= 80, "80 connections")
        robots = RobotThread(sim_robots(server.port))
        try:
            rc = server.wait(180)
        finally:
            robots.close()
    finally:
        holders.stop()
        server.kill()
    assert rc == 0, server.err.read_text()[-2000:]
    records = delivered_exactly_once(log, tokens_model())
    assert count(records, "rejected", robot=None) <= 5  # the rest are summed up
    reasons = {r["reason"] for r in records if r.kind == "rejected"}.union(
        *(r["counts"] for r in records if r.kind == "rejections")
    )
    assert "server busy" in reasons and reasons <= {"server busy", "no hello in time"}, reasons


def test_a_robot_whose_link_died_replaces_its_stale_session(tmp_path):
    async def main():
        task, port = await started(tokens_model(), tmp_path, heartbeat=1.0)
        dead = await Raw.open(port)
        dead.send(**dict(HELLO, robot=1, token=TOKENS[1]))
        await dead.expect("welcome")
        twin = await Raw.open(port)  # a second claim while the first is live
        twin.send(**dict(HELLO, robot=1, token=TOKENS[1]))
        assert (await twin.expect("error"))["reason"] == "robot already connected"
        # The first link dies without a word (no FIN): after 1.5 heartbeat periods
        # of silence, the robot's new connection takes the session over.
        await asyncio.sleep(1.8)
        again = await Raw.open(port)
        again.send(**dict(HELLO, robot=1, token=TOKENS[1]))
        assert (await again.expect("welcome"))["robot"] == 1
        impostor = await Raw.open(port)
        impostor.send(**dict(HELLO, robot=1, token="guess"))
        assert (await impostor.expect("error"))["reason"] == "bad token"
        task.cancel()
        await asyncio.gather(task, return_exceptions=True)

    run(main())
    recs = read_journal(tmp_path / "run.jsonl")
    assert count(recs, "disconnect", robot=1, why="replaced by a new connection") == 1
    assert count(recs, "hello", robot=1) == 2


def test_the_connection_limit_follows_the_fleet(tmp_path):
    fleet = Fleet(tokens_model())
    assert PermitServer(fleet, Journal(None), ServerOptions()).max_clients == 3 + 64
    assert PermitServer(fleet, Journal(None), ServerOptions(max_clients=5)).spare == 5
    done = run_cli("serve", TOKENS_SPEC, "--max-clients", "2", "--port", "0")
    assert done.returncode == 2 and "--max-clients 2 is below the spec's 3 robots" in done.stderr


class _QuietLink:
    """A link that says nothing: what a robot is before its hello."""

    peer = "127.0.0.1:40000"

    def __init__(self) -> None:
        self.closed = False

    def send(self, message: object) -> None:
        pass

    def close(self) -> None:
        self.closed = True


def test_a_fleet_connecting_at_once_is_not_told_busy():
    """Every robot is anonymous until its hello: while no robot is connected,
    all ``max_clients`` places take connections without a hello (a fleet's
    start burst is not told "server busy"); the one past them closes the oldest."""
    server = PermitServer(Fleet(tokens_model()), Journal(None), ServerOptions(max_clients=164))
    links = [_QuietLink() for _ in range(164)]

    async def main() -> None:  # the server closes links from its event loop
        for link in links:
            server._admit(link)
        assert server.stats.refused_busy == 0 and len(server.anonymous) == 164
        server._admit(_QuietLink())
        assert server.stats.refused_busy == 1 and len(server.anonymous) == 164
        assert links[0] not in {s.link for s in server.anonymous}

    run(main())


# -- 2. a full disk, and garbage ---------------------------------------------------------


def test_a_full_disk_stops_the_run_and_the_log_resumes(tmp_path):
    """The log may grow to 6,000 bytes (RLIMIT_FSIZE): about a dozen events."""
    model, port, log = tokens_model(), free_port(), tmp_path / "run.jsonl"
    robots = RobotThread(sim_robots(port))
    try:
        full = Server(
            tmp_path,
            "--port",
            str(port),
            "--log",
            "run.jsonl",
            "--heartbeat",
            "0.5",
            spec=TOKENS_SPEC,
            cwd=tmp_path,
            limits={resource.RLIMIT_FSIZE: 6000},
        )
        rc = full.wait(120)
        err = full.err.read_text()
        assert rc == 1, err
        assert "error[E856]: cannot write the run log `run.jsonl`: File too large" in err
        assert "Traceback" not in err and err.count("error[") == 1
        assert log.stat().st_size <= 6000
        before = read_journal(log)  # a log to resume: whole lines, verified
        assert before and not count(before, "end")
        resumed = Server(
            tmp_path,
            "--resume",
            "run.jsonl",
            "--port",
            str(port),
            "--heartbeat",
            "0.5",
            spec=TOKENS_SPEC,
            cwd=tmp_path,
            name="resumed",
        )
        rc = resumed.wait(120)
    finally:
        robots.close()
    assert rc == 0, resumed.err.read_text()[-2000:]
    delivered_exactly_once(log, model)


def test_a_full_disk_is_one_diagnostic_naming_the_log(tmp_path, update_golden):
    """Golden: the log has room for its start record only; robot 1's hello and
    first permit do not fit."""
    model = tokens_model()
    room = len(start_record(model, Fleet(model)).line(1, "")[0]) + 10
    shutil.copy(ROOT / TOKENS_SPEC, tmp_path / "host_tokens.des")  # short paths in the golden
    server = Server(
        tmp_path,
        "--port",
        "0",
        "--log",
        "run.jsonl",
        spec="host_tokens.des",
        cwd=tmp_path,
        limits={resource.RLIMIT_FSIZE: room},
    )

    async def robot():
        c = await Raw.open(server.port)
        c.send(**dict(HELLO, robot=1, token=TOKENS[1]))
        return await c.messages()

    got = asyncio.run(robot())
    rc = server.wait(60)
    assert rc == 1 and got == ["welcome", "resume", "stop", "error"]  # the permit never left
    check_golden(ROOT / "tests" / "cases" / "host" / "disk_full.err", server.err.read_text(), update_golden)


class FillingDisk:
    """An injected writer: ``room`` bytes fit, then ENOSPC, until :meth:`free`."""

    def __init__(self, room: int) -> None:
        self.room, self.refused = room, 0

    def __call__(self, fd: int, data) -> int:
        if self.room <= 0:
            self.refused += 1
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        n = os.write(fd, data[: self.room])
        self.room -= n
        return n

    def free(self) -> None:
        self.room = 1 << 30


def test_after_a_failed_write_nothing_more_is_written_when_space_comes_back(tmp_path):
    model, path = tokens_model(), tmp_path / "run.jsonl"
    disk = FillingDisk(4000)

    async def main():
        fleet = Fleet(model)
        journal = Journal(path, writer=disk)
        journal.append(start_record(model, fleet))
        server = PermitServer(fleet, journal, ServerOptions(port=0, heartbeat=0.5))
        port = await server.start()
        watcher = await Raw.open(port)  # robot 3, watching what the host says
        watcher.send(**dict(HELLO, robot=3, token=TOKENS[3]))
        stop = asyncio.Event()
        jobs = [asyncio.create_task(r.run(stop)) for r in sim_robots(port)[:2]]
        await asyncio.wait_for(server.finished.wait(), 60)
        seen = await watcher.messages()
        disk.free()  # space comes back while the robots keep trying
        size = path.stat().st_size
        await asyncio.sleep(1.5)
        stop.set()
        await asyncio.gather(*jobs)
        await server.close()
        journal.close()
        return server, seen, size

    server, seen, size = run(main())
    assert server.outcome == "error" and isinstance(server.log_failure, OSError)
    assert seen[-2:] == ["stop", "error"]
    assert disk.refused == 1 and path.stat().st_size == size  # not one byte more
    records = read_journal(path)
    assert not count(records, "end")
    resumed = resumed_fleet(model, str(path))
    assert resumed.ended is None and resumed.fleet.fired == count(records, "done")


def test_garbage_lines_are_summed_up_per_peer_and_the_run_goes_on(tmp_path):
    """600 unauthenticated garbage lines while the robots hold after 3 moves each."""
    release = threading.Event()

    async def main():
        task, port = await started(tokens_model(), tmp_path, heartbeat=1.0)
        stop = asyncio.Event()
        robots = sim_robots(port, hold=3, release=release)
        jobs = [asyncio.create_task(r.run(stop)) for r in robots]
        answers: list[bytes] = []
        garbage = [b"garbage %d \x00\xff{\n" % i for i in range(600)]
        t0 = time.monotonic()
        await asyncio.to_thread(send_each, port, garbage, answers)
        seconds = time.monotonic() - t0
        release.set()
        result = await asyncio.wait_for(task, 120)
        stop.set()
        await asyncio.gather(*jobs)
        return result, answers, seconds

    result, answers, seconds = run(main())
    assert result.outcome == "delivered" and result.events_fired == 53
    assert answers.count(b'{"type": "error", "reason": "not JSON"}') == 600
    records = read_journal(tmp_path / "run.jsonl")
    assert anonymous_rejections(records) == 600 == result.stats.rejected
    assert count(records, "rejected") == 5  # the first five alone, then summaries every 5 s
    assert count(records, "rejections") <= seconds / 5 + 2
    about = [x for x in (tmp_path / "run.jsonl").read_bytes().split(b"\n") if b'"kind": "rejected' in x]
    assert sum(map(len, about)) < 4096, f"{sum(map(len, about))} bytes of log about rejections"


# -- 3. untrusted strings -------------------------------------------------------------------


def test_a_lone_surrogate_or_terminal_escapes_neither_end_the_run_nor_reach_the_terminal(tmp_path):
    log = tmp_path / "run.jsonl"
    server = Server(tmp_path, "--port", "0", "--log", str(log), "--heartbeat", "0.5")
    reason = "\ud800\x1b[2J\x1b]0;owned\x07"

    async def faulty_robot():
        c = await Raw.open(server.port)
        c.send(**dict(HELLO, robot=1))
        await c.expect("welcome", timeout=30)
        p = await c.expect("permit", timeout=30)
        c.send(type="fault", seq=p["seq"], reason=reason)
        assert (await c.expect("stop", timeout=30)) is not None
        assert (await c.expect("error", timeout=30))["reason"].startswith("robot failed: ")

    asyncio.run(faulty_robot())
    robots = RobotThread([SimRobot(k, server.port) for k in (2, 3)])
    try:
        rc = server.wait(120)
    finally:
        robots.close()
    out, err = server.out.read_bytes(), server.err.read_bytes()
    assert rc == 0, err[-2000:]
    assert b"\x1b" not in out + err and b"\x07" not in out + err
    out.decode("utf-8")  # no lone surrogate reached the terminal
    assert rb"fault   robot 1 seq 1: \ud800\x1b[2J\x1b]0;owned\x07" in out
    assert out.splitlines()[-1].startswith(b"delivered: ") and b"removed robots 1" in out
    assert b"warning: robots 1, 2, 3 have no token" in err
    faults = [r for r in read_journal(log) if r.kind == "fault"]
    assert [f["reason"] for f in faults] == [reason]  # kept in the log, escaped as JSON
    again = run_cli("serve", "specs/paper_case_study.des", "--resume", str(log), "--port", "0")
    assert again.returncode == 0 and "delivered" in again.stdout  # the run ended well, for good


def test_a_mailbox_name_with_terminal_escapes_is_printed_escaped(tmp_path):
    server = Server(tmp_path, "--port", "0", "--transport", "mailbox-tcp", "--heartbeat", "0.5")
    try:
        with socket.create_connection(("127.0.0.1", server.port), timeout=30) as s:
            s.sendall(encode_frame("robot1", encode_text({"type": "heartbeat"})))
            s.sendall(encode_frame("\x1b[31mrobot2\x1b[0m", encode_text({"type": "heartbeat"})))
            wait_until(lambda: b"rejected" in server.err.read_bytes(), "the rejection")
    finally:
        server.kill()
    err = server.err.read_bytes()
    assert b"\x1b" not in err and rb"mailbox \x1b[31mrobot2\x1b[0m, expected robot1" in err


def test_an_unknown_fault_reason_fails_the_robot():
    """docs/protocol.md: after any reason but busy the robot is failed."""
    fleet = Fleet(load_model())
    (p, *_) = fleet.propose({1, 2, 3})
    fleet.issue(p)
    assert fleet.apply_fault(p.robot, p.seq, "gremlins") == "failed"
    assert fleet.slots[p.robot].status == "removed"
    assert p.dst in fleet.sup.obstacles  # it may be anywhere between its cells


# -- 4. SIGKILL and --resume ----------------------------------------------------------------


def test_sigkill_and_resume_again_and_again_fire_every_event_once(tmp_path):
    """Four SIGKILLs, each after ten more events, then the run to its end."""
    model, port, log = load_model(), free_port(), tmp_path / "run.jsonl"
    robots = RobotThread([SimRobot(k, port, move_s=0.05) for k in (1, 2, 3)])
    try:
        server = Server(tmp_path, "--port", str(port), "--log", str(log), "--heartbeat", "0.5")
        for kill in range(1, 5):
            wait_until(lambda: count(read_log(log), "done") >= 10 * kill, f"{10 * kill} events")
            os.kill(server.proc.pid, signal.SIGKILL)
            server.proc.wait()
            server = Server(
                tmp_path, "--resume", str(log), "--port", str(port), "--heartbeat", "0.5", name=f"resumed{kill}"
            )
        rc = server.wait(120)
    finally:
        robots.close()
    assert rc == 0, server.err.read_text()[-2000:]
    records = delivered_exactly_once(log, model)
    assert count(records, "resume") == 4


# -- 5. nesting, the view, silence after resume, tokens ---------------------------------


def test_deeply_nested_json_gets_an_error_and_the_server_goes_on(tmp_path):
    async def main():
        task, port = await started(tokens_model(), tmp_path)
        c = await Raw.open(port)
        c.writer.write(b"[" * 2000 + b"\n")
        assert (await c.expect("error"))["reason"] == "nested too deep"
        good = await Raw.open(port)
        good.send(**dict(HELLO, robot=1, token=TOKENS[1]))
        assert (await good.expect("welcome"))["robot"] == 1
        task.cancel()
        await asyncio.gather(task, return_exceptions=True)

    run(main())


def test_a_view_flood_leaves_the_robots_their_file_descriptors(tmp_path):
    """200 idle viewers, reopened as soon as they are closed, with 100 file
    descriptors for the whole server (RLIMIT_NOFILE): the view holds at most
    16 (and as many for a moment), so the robots' port never runs out."""
    log = tmp_path / "run.jsonl"
    server = Server(
        tmp_path,
        "--port",
        "0",
        "--view-port",
        "0",
        "--log",
        str(log),
        "--heartbeat",
        "0.5",
        limits={resource.RLIMIT_NOFILE: 100},
    )
    stop = threading.Event()
    made = view_flood(server.view_port, 200, stop)
    fds = []
    try:
        wait_until(lambda: made[0] >= 200, "200 viewers")
        robots = RobotThread([SimRobot(k, server.port) for k in (1, 2, 3)])
        try:
            while server.proc.poll() is None:
                fds.append(len(os.listdir(f"/proc/{server.proc.pid}/fd")))
                time.sleep(0.02)
            rc = server.wait(180)
        finally:
            robots.close()
    finally:
        stop.set()
        server.kill()
    err = server.err.read_text()
    assert rc == 0, err[-2000:]
    assert "Too many open files" not in err and "out of system resource" not in err, err[-2000:]
    assert max(fds) <= 16 + 16 + 3 + 20, f"the server held {max(fds)} descriptors"
    delivered_exactly_once(log, load_model())


def test_the_view_answers_its_two_pages_and_nothing_else():
    """Path traversal, odd methods, a TLS hello, headers over 8 KiB."""

    async def main():
        view = LiveView(lambda: {"robots": []})
        port = await view.start()
        got = [await asyncio.to_thread(ask_view, port, req) for req, _ in VIEW_REQUESTS]
        await view.close()
        return got

    assert run(main()) == [want for _, want in VIEW_REQUESTS]


def test_a_robot_that_never_comes_back_after_resume_falls_silent(tmp_path):
    port, log = free_port(), tmp_path / "run.jsonl"
    others = RobotThread(sim_robots(port)[:2])
    lost = RobotThread([SimRobot(3, port, token=TOKENS[3], hold=2)])  # two moves, then a permit held
    try:
        first = Server(tmp_path, "--port", str(port), "--log", str(log), "--heartbeat", "0.5", spec=TOKENS_SPEC)
        wait_until(
            lambda: count(read_log(log), "done", robot=3) >= 2 and count(read_log(log), "done") >= 10, "robot 3 holding"
        )
        first.kill()
        lost.close()  # robot 3 is gone for good
        resumed = Server(
            tmp_path,
            "--resume",
            str(log),
            "--port",
            str(port),
            "--heartbeat",
            "0.5",
            "--on-silence",
            "remove",
            spec=TOKENS_SPEC,
            name="resumed",
        )
        rc = resumed.wait(120)
    finally:
        others.close()
        lost.close()
    assert rc in (0, 1), resumed.err.read_text()[-2000:]
    after = read_log(log)
    after = after[max(i for i, r in enumerate(after) if r.kind == "resume") :]
    assert count(after, "silent", robot=3) == 1 and count(after, "remove", robot=3) == 1
    assert count(after, "end") == 1


def test_tokens_are_compared_in_constant_time(monkeypatch):
    import hmac

    calls = []
    real = hmac.compare_digest

    def spy(a, b):
        calls.append((a, b))
        return real(a, b)

    monkeypatch.setattr(hmac, "compare_digest", spy)
    fleet = Fleet(tokens_model())
    assert fleet.token_ok(1, TOKENS[1]) and not fleet.token_ok(1, "r1-7f3b")
    assert not fleet.token_ok(1, "\ud800\u00e9")  # not ASCII, not even UTF-8: no exception
    assert len(calls) == 3 and all(isinstance(a, bytes) for a, _ in calls)
