"""The host attacked on loopback, at full size: what each attack tried, whether the
host held, and what it cost (the server's peak RSS, seconds).

Each attack runs `lookahead serve` as a child process (tests/host_support.py)
with light simulated robots (tests/host_clients.py) and the attack clients of
tests/host_attacks.py, the same the attack suite uses at smaller counts
(tests/test_host_attacks.py, test_host_hostile.py, test_host_log.py).
"Held" is checked, not assumed: the run delivers 53 events, each once (the
log replayed cell by cell), or the refusal is the diagnostic expected.
Prints a Markdown table.

    python benchmarks/attacks.py [--only NAME ...] [--quick]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import resource
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from host_attacks import (  # noqa: E402
    TAMPERS,
    VIEW_REQUESTS,
    Holders,
    PeakRss,
    ask_view,
    hostile_payloads,
    in_threads,
    rss_kib,
    scripted_log,
    send_big,
    send_each,
    slowloris,
    storm,
    tampered,
    view_flood,
)
from host_clients import RobotThread, SimRobot  # noqa: E402
from host_support import Server, check_log, load_model, read_log  # noqa: E402

from lookahead_dsl.host.mailbox import encode_frame, encode_text  # noqa: E402

TOKENS_SPEC = "specs/host_tokens.des"
TOKENS = {1: "r1-7f3a", 2: "r2-c41d", 3: "r3-09be"}
CASE = "specs/paper_case_study.des"
HELLO = {"type": "hello", "token": "", "cell": 0, "heading": "south", "last_seq": 0, "moving": False}


class Trial:
    """One attack's row: what was tried, whether the host held, what it cost."""

    def __init__(self, name: str, tried: str) -> None:
        self.name, self.tried, self.notes = name, tried, []
        self.held: bool | None = None
        self.rss = 0
        self.t0 = time.monotonic()
        self.seconds = 0.0

    def row(self) -> str:
        held = {True: "yes", False: "**no**", None: "?"}[self.held]
        figure = f"peak RSS {self.rss / 1024:.1f} MiB, {self.seconds:.1f} s"
        if self.notes:
            figure += "; " + "; ".join(self.notes)
        return f"| {self.name} | {self.tried} | {held} | {figure} |"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(pred, timeout: float = 300.0) -> bool:
    deadline = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def delivered_once(log: Path, spec: str) -> bool:
    try:
        figures = check_log(read_log(log), load_model(spec))
    except AssertionError:
        return False
    return figures["outcome"] == "delivered" and len(figures["fired"]) == 53


def robots_for(spec: str, port: int, **kw) -> RobotThread:
    tokens = TOKENS if spec == TOKENS_SPEC else {k: "" for k in TOKENS}
    return RobotThread([SimRobot(k, port, token=tokens[k], **kw) for k in (1, 2, 3)])


def served_run(
    trial: Trial, tmp: Path, attack, spec: str = TOKENS_SPEC, *args: str, limits=None, hold: int | None = None
) -> tuple[Server, Path]:
    """A run with ``attack(server)`` going on (robots held after ``hold`` moves
    until it returns); the trial holds when the run delivers 53 events once."""
    log = tmp / f"{trial.name.split()[0]}.jsonl"
    server = Server(
        tmp,
        "--port",
        "0",
        "--log",
        str(log),
        "--heartbeat",
        "1.0",
        *args,
        spec=spec,
        limits=limits,
        name=f"serve-{len(list(tmp.iterdir()))}",
    )
    rss = PeakRss(server.proc.pid)
    release = threading.Event()
    robots = robots_for(spec, server.port, hold=hold, release=release)
    try:
        if hold is not None:
            wait_until(lambda: sum(r.kind == "done" for r in read_log(log)) >= 3 * hold)
        attack(server)
        release.set()
        rc = server.wait(600)
    finally:
        robots.close()
        server.kill()
        trial.rss = rss.stop()
        trial.seconds = time.monotonic() - trial.t0
    trial.held = rc == 0 and delivered_once(log, spec)
    return server, log


def run_measured(cmd: list[str], cwd: Path) -> tuple[int, str, float, int]:
    """(exit status, stderr, seconds, peak RSS KiB) of a command."""
    t0 = time.monotonic()
    proc = subprocess.Popen(
        cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=dict(os.environ, PYTHONPATH=str(ROOT))
    )
    err = proc.stderr.read().decode("utf-8", "replace")
    _, status, usage = os.wait4(proc.pid, 0)
    return os.waitstatus_to_exitcode(status), err, time.monotonic() - t0, usage.ru_maxrss


# -- the attacks ----------------------------------------------------------------------------


def anonymous(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial(
        "64 anonymous connections",
        "64 connections that send heartbeats and never hello, reopened at once when closed, during the whole run",
    )
    holders: list[Holders] = []

    def attack(server):
        holders.append(Holders(server.port, 64, heartbeat=True))
        wait_until(lambda: holders[0].opened >= 64)

    try:
        served_run(t, tmp, attack)
    finally:
        for h in holders:
            h.stop()
    t.notes.append(f"{holders[0].opened} connections made; robots served, 53 events fired")
    return [t]


def full_disk(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial("full disk", "RLIMIT_FSIZE 6,000 B on the log mid-run, then --resume with room")
    port, log = free_port(), tmp / "disk.jsonl"
    robots = robots_for(TOKENS_SPEC, port)
    try:
        full = Server(
            tmp,
            "--port",
            str(port),
            "--log",
            log.name,
            "--heartbeat",
            "1.0",
            spec=TOKENS_SPEC,
            cwd=tmp,
            limits={resource.RLIMIT_FSIZE: 6000},
            name="disk-full",
        )
        rss = PeakRss(full.proc.pid)
        rc1 = full.wait(300)
        stopped = time.monotonic() - t.t0
        err = full.err.read_text()
        ok1 = rc1 == 1 and "error[E856]" in err and f"`{log.name}`" in err and "Traceback" not in err
        resumed = Server(
            tmp,
            "--resume",
            log.name,
            "--port",
            str(port),
            "--heartbeat",
            "1.0",
            spec=TOKENS_SPEC,
            cwd=tmp,
            name="disk-resumed",
        )
        rc2 = resumed.wait(300)
    finally:
        robots.close()
    t.rss, t.seconds = rss.stop(), time.monotonic() - t.t0
    t.held = ok1 and rc2 == 0 and delivered_once(log, TOKENS_SPEC)
    t.notes.append(f"exit {rc1} with E856 naming the log after {stopped:.1f} s; resumed: exit {rc2}, 53 events once")
    return [t]


def garbage(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial("600 garbage lines", "600 connections of one unauthenticated line of garbage each")

    def attack(server):
        send_each(server.port, [b"garbage %d \x00\xff{\n" % i for i in range(600)], [])

    _, log = served_run(t, tmp, attack, hold=3)
    about = [x for x in log.read_bytes().split(b"\n") if b'"kind": "rejected' in x]
    t.notes.append(
        f"log: {len(about)} lines, {sum(map(len, about)):,} B about rejections (the whole log {log.stat().st_size:,} B)"
    )
    return [t]


def strings(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial(
        "lone surrogates, terminal escapes",
        "a fault reason `\\ud800` + ESC [2J + OSC title; a mailbox name with ESC [31m",
    )
    log = tmp / "strings.jsonl"
    server = Server(tmp, "--port", "0", "--log", str(log), "--heartbeat", "1.0", name="strings")
    rss = PeakRss(server.proc.pid)

    def faulty() -> None:
        with socket.create_connection(("127.0.0.1", server.port), timeout=60) as s:
            f = s.makefile("rb")
            s.sendall(json.dumps(dict(HELLO, robot=1)).encode() + b"\n")
            while (msg := json.loads(f.readline()))["type"] != "permit":
                pass
            reason = "\ud800\x1b[2J\x1b]0;owned\x07"
            s.sendall(json.dumps({"type": "fault", "seq": msg["seq"], "reason": reason}).encode() + b"\n")
            while f.readline():
                pass

    faulty()
    robots = RobotThread([SimRobot(k, server.port) for k in (2, 3)])
    try:
        rc = server.wait(300)
    finally:
        robots.close()
    mail = Server(tmp, "--port", "0", "--transport", "mailbox-tcp", name="mailbox")
    with socket.create_connection(("127.0.0.1", mail.port), timeout=30) as s:
        s.sendall(encode_frame("robot1", encode_text({"type": "heartbeat"})))
        s.sendall(encode_frame("\x1b[31mrobot2", encode_text({"type": "heartbeat"})))
        wait_until(lambda: b"rejected" in mail.err.read_bytes(), 60)
    mail.kill()
    shown = server.out.read_bytes() + server.err.read_bytes() + mail.err.read_bytes()
    t.rss, t.seconds = rss.stop(), time.monotonic() - t.t0
    t.held = rc == 0 and b"\x1b" not in shown and b"\x07" not in shown
    t.notes.append(f"exit {rc} (robot 1 failed and removed, 2 and 3 delivered); no control byte on the terminal")
    return [t]


def tampering(tmp: Path, quick: bool) -> list[Trial]:
    base = tmp / "base.jsonl"
    scripted_log(load_model(CASE), base, 6)
    trials = []
    for name in sorted(TAMPERS) + ["spec_changed"]:
        t = Trial(f"log: {name.replace('_', ' ')}", "--resume of the case study's log after 6 events")
        log = tmp / f"{name}.jsonl"
        if name == "spec_changed":
            shutil.copy(base, log)
            spec, code, line = TOKENS_SPEC, "E851", 1
        else:
            line = tampered(base, name, log)
            spec, code = CASE, TAMPERS[name][1]
        rc, err, t.seconds, t.rss = run_measured(
            [sys.executable, "-m", "lookahead_dsl", "serve", str(ROOT / spec), "--resume", log.name, "--port", "0"], tmp
        )
        t.held = rc == 1 and f"{log.name}:{line}:" in err and f"error[{code}]" in err and "Traceback" not in err
        t.notes.append(f"exit {rc}, {code} at line {line}")
        trials.append(t)
    return trials


def nested(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial("nested JSON", "200 connections sending `[` x 2,000 (half of them closed again) during a run")
    answers: list[bytes] = []

    def attack(server):
        deep = [b"[" * 2000 + b"\n", b"[" * 2000 + b"]" * 2000 + b"\n"] * 100
        send_each(server.port, deep, answers)

    served_run(t, tmp, attack, hold=3)
    ok = sum(a == b'{"type": "error", "reason": "nested too deep"}' for a in answers)
    t.held = t.held and ok == len(answers)
    t.notes.append(f"{ok} of {len(answers)} answered `error: nested too deep`")
    return [t]


def view(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial("view-port flood", "200 idle viewers reopened as soon as closed, RLIMIT_NOFILE 160")
    stop = threading.Event()
    made: list[list[int]] = []

    def attack(server):
        made.append(view_flood(server.view_port, 200, stop))
        wait_until(lambda: made[0][0] >= 200)

    try:
        served_run(t, tmp, attack, CASE, "--view-port", "0", limits={resource.RLIMIT_NOFILE: 160}, hold=3)
    finally:
        stop.set()
    t.notes.append(f"{made[0][0]:,} viewer connections; robots served")
    return [t]


def view_requests(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial(
        "view: traversal, odd methods",
        f"{len(VIEW_REQUESTS)} requests: ../ and %2e%2e paths, "
        "POST, DELETE, TRACE, CONNECT, a TLS hello, 9 KB of headers, during a run",
    )
    got: list = []

    def attack(server):
        got.extend(ask_view(server.view_port, req) for req, _ in VIEW_REQUESTS)

    served_run(t, tmp, attack, CASE, "--view-port", "0", hold=3)
    t.held = t.held and got == [want for _, want in VIEW_REQUESTS]
    t.notes.append("only / and /state.json served (404, 405 or closed otherwise)")
    return [t]


def silent_after_resume(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial("silent robot after resume", "SIGKILL, then --resume --on-silence remove; robot 3 never comes back")
    port, log = free_port(), tmp / "silent.jsonl"
    others = RobotThread([SimRobot(k, port, token=TOKENS[k]) for k in (1, 2)])
    lost = RobotThread([SimRobot(3, port, token=TOKENS[3], hold=2)])
    try:
        first = Server(
            tmp, "--port", str(port), "--log", str(log), "--heartbeat", "1.0", spec=TOKENS_SPEC, name="silent-1"
        )
        wait_until(lambda: sum(r.kind == "done" for r in read_log(log)) >= 10)
        first.kill()
        lost.close()
        resumed = Server(
            tmp,
            "--resume",
            str(log),
            "--port",
            str(port),
            "--heartbeat",
            "1.0",
            "--on-silence",
            "remove",
            spec=TOKENS_SPEC,
            name="silent-2",
        )
        rss = PeakRss(resumed.proc.pid)
        rc = resumed.wait(300)
    finally:
        others.close()
        lost.close()
    t.rss, t.seconds = rss.stop(), time.monotonic() - t.t0
    recs = read_log(log)
    t.held = rc in (0, 1) and any(r.kind == "remove" and r["robot"] == 3 for r in recs)
    t.notes.append(f"robot 3 silent, removed; exit {rc}")
    return [t]


MALFORMED_FIELDS = {
    "hello": HELLO | {"robot": 1},
    "ack": {"seq": 1},
    "done": {"seq": 1, "cell": 7},
    "fault": {"seq": 1, "reason": "busy"},
}


def malformed_lines() -> list[bytes]:
    """Lines the protocol forbids: not JSON, not objects, no type, every required
    field missing or mistyped in turn, too long, not UTF-8."""
    out = [
        b"not json\n",
        b"\xff\xfe\n",
        b"{\n",
        b'{"type": "hello",}\n',
        b"\n",
        b"\x00\x00\n",
        b"[1, 2]\n",
        b"7\n",
        b'"hello"\n',
        b"null\n",
        b"true\n",
        b'{"robot": 1}\n',
        b'{"type": 7}\n',
        b'{"type": null}\n',
        b'{"type": ["hello"]}\n',
        b'{"type": "heartbeat", "pad": "' + b"x" * 5000 + b'"}\n',
        b"   \r\n",
        b'\xef\xbb\xbf{"type": "heartbeat"}\n',
        b'{"type": "heartbeat"} trailing\n',
        b'{"type": "ack", "seq": NaN}\n',
        b'{"type": "ack", "seq": 1e400}\n',
        b'{"type": "ack", "seq": 1.0}\n',
        '{"type": "heartbeat"}\n'.encode("utf-16"),
        b'{"type": "\\ud800"}\n',
    ]
    for kind, fields in MALFORMED_FIELDS.items():
        msg = dict(fields, type=kind) if kind != "hello" else dict(fields)
        for name in fields:
            if name == "type":
                continue
            out.append(json.dumps({k: v for k, v in msg.items() if k != name}).encode() + b"\n")
            bad = "1" if not isinstance(fields[name], str) else 1
            out.append(json.dumps(dict(msg, **{name: bad})).encode() + b"\n")
    return out


def malformed(tmp: Path, quick: bool) -> list[Trial]:
    lines = malformed_lines()
    t = Trial(f"{len(lines)} malformed lines", "each on its own connection, during a run")
    answers: list[bytes] = []
    served_run(t, tmp, lambda server: send_each(server.port, lines, answers), hold=3)
    ok = sum(a.startswith(b'{"type": "error"') for a in answers)
    t.held = t.held and ok == len(lines)
    t.notes.append(f"{ok} answered `error`")
    return [t]


def tricks(tmp: Path, quick: bool) -> list[Trial]:
    t = Trial(
        "protocol tricks",
        "forged, stale, replayed done/ack/fault/permit by a robot; wrong and "
        "other robots' tokens, a second live claim, seq ahead, two robots on one connection, "
        "reports before hello",
    )
    log = tmp / "tricks.jsonl"
    server = Server(tmp, "--port", "0", "--log", str(log), "--heartbeat", "1.0", spec=TOKENS_SPEC, name="tricks")
    rss = PeakRss(server.proc.pid)
    robots = None
    try:
        tried, first = asyncio.run(_tricks(server.port))
        robots = RobotThread(
            [SimRobot(1, server.port, token=TOKENS[1], cell=first["to"], last_seq=1, heading=first["dir"])]
            + [SimRobot(k, server.port, token=TOKENS[k]) for k in (2, 3)]
        )
        rc = server.wait(300)
    finally:
        if robots:
            robots.close()
        server.kill()
    t.rss, t.seconds = rss.stop(), time.monotonic() - t.t0
    t.tried = f"{tried} tricks: " + t.tried
    t.held = rc == 0 and delivered_once(log, TOKENS_SPEC)
    t.notes.append("each refused or ignored; 53 events once")
    return [t]


async def _tricks(port: int) -> tuple[int, dict]:
    """Robot 1's first move with tricks around it, then tricks at the door;
    (how many tricks, robot 1's first permit)."""
    from host_clients import Raw

    c = await Raw.open(port)
    c.send(**dict(HELLO, robot=1, token=TOKENS[1]))
    await c.expect("welcome")
    p = await c.expect("permit")
    moves = [
        {"type": "ack", "seq": 5},
        {"type": "done", "seq": 2, "cell": 6},
        {"type": "done", "seq": 1, "cell": 8},
        {"type": "ack", "seq": -1},
        {"type": "fault", "seq": 9, "reason": "busy"},
        {"type": "done", "seq": 0, "cell": 0},
    ]
    after = [
        {"type": "ack", "seq": 1},
        {"type": "done", "seq": 1, "cell": p["to"]},
        {"type": "fault", "seq": 1, "reason": "busy"},
        dict(p),
        {"type": "welcome", "robot": 1, "seq": 0},
        {"type": "stop"},
    ]
    for msg in moves + [{"type": "ack", "seq": 1}, {"type": "done", "seq": 1, "cell": p["to"]}] + after:
        c.send(**msg)
    await c.expect("permit")  # the next one: the tricks did no harm
    tried = len(moves) + len(after)
    for reason, hello in (
        ("bad token", {"robot": 2, "token": "wrong"}),
        ("bad token", {"robot": 2, "token": TOKENS[3]}),  # another robot's token
        ("unknown robot", {"robot": 9}),
        ("robot already connected", {"robot": 1, "token": TOKENS[1]}),  # robot 1 is live
        ("seq ahead of host", {"robot": 3, "token": TOKENS[3], "last_seq": 99}),
    ):
        d = await Raw.open(port)
        d.send(**dict(HELLO, **hello))
        assert (await d.expect("error"))["reason"] == reason, reason
        tried += 1
    early = await Raw.open(port)
    early.send(type="done", seq=1, cell=7)
    assert (await early.expect("error"))["reason"] == "hello first"
    c.send(**dict(HELLO, robot=2, token=TOKENS[2]))  # a second robot on robot 1's connection
    assert (await c.expect("error"))["reason"] == "one robot per connection"
    return tried + 2, p


def big_lines(tmp: Path, quick: bool) -> list[Trial]:
    n, size = (2, 10) if quick else (8, 100)
    t = Trial(f"{n} x {size} MB lines", "each a line without newline, all at once, during a run")
    done: list[int] = []
    served_run(t, tmp, lambda s: in_threads([lambda: send_big(s.port, size * 2**20, done)] * n), hold=3)
    t.notes.append(f"{len(done)} cut off after 4 KiB")
    return [t]


def loris(tmp: Path, quick: bool) -> list[Trial]:
    n = 100 if quick else 500
    t = Trial(f"slowloris {n}", f"{n} connections sending a hello one byte per 0.1 s for 6 s")
    closed = [0]
    served_run(t, tmp, lambda s: closed.__setitem__(0, slowloris(s.port, n, 60)), hold=3)
    t.notes.append(f"{closed[0]} closed by the server (no hello in 3 s)")
    return [t]


def connection_storm(tmp: Path, quick: bool) -> list[Trial]:
    n = 500 if quick else 2000
    t = Trial(f"connection storm {n:,}", f"{n:,} connections opened and closed at once from 4 threads")
    ok: list[int] = []
    served_run(t, tmp, lambda s: in_threads([lambda: ok.append(storm(s.port, n // 4))] * 4), hold=3)
    t.notes.append(f"{sum(ok):,} connected")
    return [t]


def flood(tmp: Path, quick: bool) -> list[Trial]:
    n = 2000 if quick else 10_000
    t = Trial(f"flood of {n:,} hostile messages", "each on its own connection, 4 threads, during a run")
    answers: list[bytes] = []
    spent = [0.0]

    def attack(server):
        payloads = hostile_payloads(random.Random(7), n, [b'{"type": "permit", "seq": 1}'])
        spent[0] = in_threads([lambda i=i: send_each(server.port, payloads[i::4], answers) for i in range(4)])

    served_run(t, tmp, attack, hold=3)
    t.notes.append(f"{n / spent[0]:,.0f} messages/s ({spent[0]:.1f} s); {len(answers):,} answered")
    return [t]


def sigkills(tmp: Path, quick: bool) -> list[Trial]:
    target = 10 if quick else 41
    t = Trial(
        f"{target} SIGKILLs + --resume",
        "SIGKILL once at least one more event has fired since the last start, then --resume",
    )
    port, log = free_port(), tmp / "kills.jsonl"
    robots = RobotThread([SimRobot(k, port, move_s=0.2) for k in (1, 2, 3)])
    peak, kills = 0, 0
    done = lambda: sum(r.kind == "done" for r in read_log(log))  # noqa: E731
    try:
        server = Server(tmp, "--port", str(port), "--log", str(log), "--heartbeat", "1.0", spec=CASE, name="k0")
        while kills < target and wait_until(lambda: done() >= kills + 5 or server.proc.poll() is not None):
            if server.proc.poll() is not None:
                break  # the run ended first
            peak = max(peak, rss_kib(server.proc.pid) or 0)
            os.kill(server.proc.pid, signal.SIGKILL)
            server.proc.wait()
            kills += 1
            server = Server(
                tmp, "--resume", str(log), "--port", str(port), "--heartbeat", "1.0", spec=CASE, name=f"k{kills}"
            )
        rc = server.wait(300)
    finally:
        robots.close()
    t.rss, t.seconds = peak, time.monotonic() - t.t0
    t.held = rc == 0 and delivered_once(log, CASE) and kills == target
    t.notes.append(f"{kills} kills; 53 events, each exactly once")
    return [t]


ATTACKS = {
    "anonymous": anonymous,
    "full-disk": full_disk,
    "garbage": garbage,
    "strings": strings,
    "tampering": tampering,
    "nested": nested,
    "view": view,
    "view-requests": view_requests,
    "silent": silent_after_resume,
    "malformed": malformed,
    "tricks": tricks,
    "big-lines": big_lines,
    "slowloris": loris,
    "storm": connection_storm,
    "flood": flood,
    "sigkill": sigkills,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", choices=sorted(ATTACKS), help="run only these attacks")
    ap.add_argument("--quick", action="store_true", help="smaller counts")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.only or list(ATTACKS):
            folder = Path(tmp) / name
            folder.mkdir()
            for trial in ATTACKS[name](folder, args.quick):
                print(trial.row(), flush=True)
                rows.append(trial)
    print("\n| attack | tried | held | figure (RSS, time) |\n|---|---|---|---|")
    for trial in rows:
        print(trial.row())
    print(f"\n{sum(bool(t.held) for t in rows)} of {len(rows)} held; load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
