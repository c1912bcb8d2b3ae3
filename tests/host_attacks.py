"""Hostile clients and damaged logs for the host's attack suite (tests/test_host_attacks.py,
tests/test_host_hostile.py) and for benchmarks/attacks.py, which runs the same
attacks at larger counts and prints what they cost the server.

Everything here talks to 127.0.0.1 only.  Each attack takes a count; none
depends on the machine's speed for its outcome (timeouts only end a client
that would otherwise hang)."""

from __future__ import annotations

import json
import random
import socket
import threading
import time
from pathlib import Path
from typing import Callable

CLIENT_TIMEOUT = 120.0  # seconds: only a guard against a client that hangs for good
HELLO = {"type": "hello", "robot": 1, "token": "", "cell": 0, "heading": "south", "last_seq": 0, "moving": False}


def rss_kib(pid: int) -> int | None:
    """The resident set of process ``pid`` in KiB (None once it has exited)."""
    try:
        with open(f"/proc/{pid}/status") as status:
            lines = status.readlines()
        for line in lines:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


class PeakRss:
    """Samples a process's RSS in a thread until stopped; ``peak`` in KiB."""

    def __init__(self, pid: int) -> None:
        self.pid, self.peak, self.first = pid, 0, rss_kib(pid) or 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            self.peak = max(self.peak, rss_kib(self.pid) or 0)
            time.sleep(0.05)

    def stop(self) -> int:
        self._stop.set()
        self._thread.join()
        return self.peak


# -- messages and connections --------------------------------------------------------


def hostile_payloads(rng: random.Random, count: int, replay: list[bytes]) -> list[bytes]:
    """``count`` malformed or hostile lines, each for its own connection: random
    bytes, wrong tokens, unknown robots, host messages replayed, reports before
    hello, mistyped fields, JSON that is not an object, lines cut short."""
    out = []
    for i in range(count):
        k = i % 8
        if k == 0:
            out.append(bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 300))) + b"\n")
        elif k == 1:
            out.append(line(dict(HELLO, robot=rng.randint(1, 3), token="x" * rng.randint(0, 9))))
        elif k == 2:
            out.append(line(dict(HELLO, robot=rng.choice([0, 4, 99, -1]))))
        elif k == 3:
            out.append(rng.choice(replay) + b"\n")  # a host permit, replayed at the host
        elif k == 4:
            out.append(line({"type": "done", "seq": rng.randint(1, 30), "cell": 71}))
        elif k == 5:
            out.append(line(dict(HELLO, robot=str(rng.randint(1, 3)), moving="no")))
        elif k == 6:
            out.append(b"[1, 2, 3]\n" if rng.random() < 0.5 else b'{"no": "type"}\n')
        else:
            out.append(b'{"type": "hello", "robot": 1' + b" " * rng.randint(0, 100) + b"\n")
    return out


def line(msg: dict) -> bytes:
    return json.dumps(msg).encode() + b"\n"


def send_each(port: int, payloads: list[bytes], answers: list[bytes]) -> None:
    """Each payload on its own connection, read to the end; the first reply
    line of each is appended to ``answers`` (b"" when none came)."""
    for data in payloads:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=CLIENT_TIMEOUT) as s:
                s.sendall(data)
                s.shutdown(socket.SHUT_WR)
                got = b""
                while chunk := s.recv(4096):
                    got += chunk
            answers.append(got.split(b"\n", 1)[0])
        except OSError:
            answers.append(b"")  # cut off (a line too long is refused mid-send)


def send_big(port: int, size: int, done: list[int]) -> None:
    """One line of ``size`` bytes (no newline); the server cuts it off after 4 KiB."""
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=CLIENT_TIMEOUT) as s:
            chunk = b"A" * 65536
            for _ in range(size // len(chunk)):
                s.sendall(chunk)
    except OSError:
        pass
    done.append(1)


def in_threads(jobs: list[Callable[[], None]]) -> float:
    """Run ``jobs`` at once, each in a thread; the seconds until all are done."""
    threads = [threading.Thread(target=j) for j in jobs]
    t0 = time.monotonic()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.monotonic() - t0


class Holders:
    """``count`` connections that never say hello (optionally sending heartbeats,
    which once kept them open), opened again as soon as the server closes one,
    until :meth:`stop`.  ``opened`` counts the connections made."""

    def __init__(self, port: int, count: int, heartbeat: bool = True, data: bytes = b"") -> None:
        self.port, self.heartbeat, self.data = port, heartbeat, data
        self.opened = 0
        self._stop = threading.Event()
        self._threads = [threading.Thread(target=self._hold, daemon=True) for _ in range(count)]
        for t in self._threads:
            t.start()

    def _hold(self) -> None:
        while not self._stop.is_set():
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=1.0) as s:
                    self.opened += 1
                    if self.data:
                        s.sendall(self.data)
                    self._keep(s)
            except OSError:
                time.sleep(0.05)

    def _keep(self, s: socket.socket) -> None:
        s.settimeout(0.1)
        while not self._stop.is_set():
            if self.heartbeat:
                s.sendall(b'{"type": "heartbeat"}\n')
            try:
                if s.recv(4096) == b"":
                    return  # closed by the server
            except TimeoutError:
                pass

    def stop(self) -> None:
        self._stop.set()
        for t in self._threads:
            t.join(5)


def slowloris(port: int, count: int, rounds: int, gap: float = 0.1) -> int:
    """``count`` connections each sending one byte of a hello per ``gap`` seconds,
    ``rounds`` times; returns how many the server had closed by then."""
    socks = []
    for _ in range(count):
        try:
            socks.append(socket.create_connection(("127.0.0.1", port), timeout=CLIENT_TIMEOUT))
        except OSError:
            pass
    text = json.dumps(HELLO).encode()
    closed = set()
    for i in range(rounds):
        for k, s in enumerate(socks):
            if k in closed:
                continue
            try:
                s.sendall(text[i % len(text) : i % len(text) + 1])
            except OSError:
                closed.add(k)
        time.sleep(gap)
    for s in socks:
        s.close()
    return len(closed)


def storm(port: int, count: int) -> int:
    """``count`` connections opened and closed at once; returns how many connected."""
    ok = 0
    for _ in range(count):
        try:
            socket.create_connection(("127.0.0.1", port), timeout=CLIENT_TIMEOUT).close()
            ok += 1
        except OSError:
            pass
    return ok


def view_flood(port: int, count: int, stop: threading.Event) -> list[int]:
    """Keep ``count`` idle connections to the live view open (reopening those the
    server closes) until ``stop``; returns [connections made]."""
    made = [0]

    def hold() -> None:
        while not stop.is_set():
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=1.0) as s:
                    made[0] += 1
                    s.settimeout(0.2)
                    while not stop.is_set():
                        try:
                            if s.recv(4096) == b"":
                                break
                        except TimeoutError:
                            pass
            except OSError:
                time.sleep(0.01)

    for _ in range(count):
        threading.Thread(target=hold, daemon=True).start()
    return made


VIEW_REQUESTS = [  # (request, the status the live view must answer; None: no answer, closed)
    (b"GET /../../../../etc/passwd HTTP/1.1\r\n\r\n", 404),
    (b"GET /%2e%2e/%2e%2e/etc/passwd HTTP/1.1\r\n\r\n", 404),
    (b"GET /state.json/../../etc/passwd HTTP/1.1\r\n\r\n", 404),
    (b"GET //etc/passwd HTTP/1.1\r\n\r\n", 404),
    (b"GET /view.html HTTP/1.1\r\n\r\n", 404),
    (b"GET /index.html?x=<script> HTTP/1.1\r\n\r\n", 200),
    (b"GET /state.json HTTP/1.1\r\n\r\n", 200),
    (b"POST /state.json HTTP/1.1\r\nContent-Length: 3\r\n\r\nabc", 405),
    (b"DELETE / HTTP/1.1\r\n\r\n", 405),
    (b"OPTIONS * HTTP/1.1\r\n\r\n", 405),
    (b"TRACE / HTTP/1.1\r\n\r\n", 405),
    (b"CONNECT 127.0.0.1:22 HTTP/1.1\r\n\r\n", 405),
    (b"GET\r\n\r\n", 405),
    (b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03\r\n\r\n", 405),  # a TLS hello
    (b"GET / HTTP/1.1\r\nX: " + b"a" * 9000 + b"\r\n\r\n", None),  # headers over 8 KiB
]


def ask_view(port: int, request: bytes) -> int | None:
    """The status the live view answers ``request`` with (None: closed without one)."""
    with socket.create_connection(("127.0.0.1", port), timeout=CLIENT_TIMEOUT) as s:
        try:
            s.sendall(request)
            s.shutdown(socket.SHUT_WR)
            head = s.recv(64)
        except OSError:
            return None
    parts = head.split(b" ")
    return int(parts[1]) if head.startswith(b"HTTP/1.1 ") and len(parts) > 1 else None


# -- run logs: a deterministic one, and damage done to it -----------------------------


def scripted_log(model, path: Path, events: int):
    """Write the log of a run of ``model`` whose robots report in robot order, up
    to ``events`` fired, with the records the server writes; returns the fleet."""
    from lookahead_dsl.host.fleet import Fleet
    from lookahead_dsl.host.journal import Journal, Record
    from lookahead_dsl.host.run import start_record

    fleet = Fleet(model)
    journal = Journal(path)
    journal.append(start_record(model, fleet))
    while fleet.fired < events and fleet.outcome() is None:
        for p in fleet.propose(set(fleet.state)):
            journal.append(p.record())
            fleet.issue(p)
        p = min(fleet.outstanding(), key=lambda q: q.robot)
        journal.append(Record.make("ack", robot=p.robot, seq=p.seq))
        fleet.apply_ack(p.robot, p.seq)
        journal.append(Record.make("done", robot=p.robot, seq=p.seq, cell=p.dst, event=p.event, count=fleet.fired + 1))
        fleet.apply_done(p.robot, p.seq)
    for p in fleet.propose(set(fleet.state)):
        journal.append(p.record())
        fleet.issue(p)
    journal.close()
    return fleet


def rechain(lines: list[bytes]) -> list[bytes]:
    """The lines with their indices and hashes made again, as a forger would."""
    from lookahead_dsl.host.journal import Record

    out, prev = [], ""
    for i, raw in enumerate(lines, start=1):
        obj = json.loads(raw)
        kind = obj.pop("kind")
        del obj["i"], obj["h"]
        text, prev = Record(kind, obj).line(i, prev)
        out.append(text.rstrip(b"\n"))
    return out


def _last_permit(lines: list[bytes]) -> int:
    return max(i for i, raw in enumerate(lines) if b'"kind": "permit"' in raw)


def _flip(lines: list[bytes], field: bytes) -> list[bytes]:
    """One bit flipped in a digit of ``field`` of the last permit (37 -> 33 style)."""
    i = _last_permit(lines)
    raw = bytearray(lines[i])
    at = raw.index(field) + len(field)
    while chr(raw[at + 1]).isdigit():
        at += 1  # the last digit: a digit it stays
    raw[at] ^= 0x04 if raw[at] & 0x04 else 0x02 if raw[at] & 0x02 else 0x01
    return lines[:i] + [bytes(raw)] + lines[i + 1 :]


def _mid_end(lines: list[bytes]) -> list[bytes]:
    mid = len(lines) // 2
    end = b'{"i": 0, "kind": "end", "outcome": "error", "events": 3, "h": ""}'
    return rechain(lines[:mid] + [end] + lines[mid:])


def _forged_move(lines: list[bytes]) -> list[bytes]:
    """The last permit sent somewhere its robot cannot go, with the chain made again."""
    i = _last_permit(lines)
    obj = json.loads(lines[i])
    obj["to"] = 71
    return rechain(lines[:i] + [json.dumps(obj).encode()] + lines[i + 1 :])


def _unversioned(lines: list[bytes]) -> list[bytes]:
    """The log as the host wrote it before the format had a version."""
    out = []
    for raw in lines:
        obj = json.loads(raw)
        for key in ("i", "h", "format", "spec_hash"):
            obj.pop(key, None)
        out.append(json.dumps(obj, sort_keys=True).encode())
    return out


def _other_format(lines: list[bytes]) -> list[bytes]:
    first = json.loads(lines[0])
    first["format"] = 2
    return rechain([json.dumps(first).encode()] + lines[1:])


# Each kind of damage: (what it does to the lines, the code --resume answers, the line it names).
TAMPERS: dict[str, tuple[Callable[[list[bytes]], list[bytes]], str, Callable[[list[bytes]], int]]] = {
    "bit_flip_permit_to": (lambda ls: _flip(ls, b'"to": '), "E854", lambda ls: _last_permit(ls) + 1),
    "bit_flip_permit_event": (lambda ls: _flip(ls, b'"event": '), "E854", lambda ls: _last_permit(ls) + 1),
    "deleted_line": (lambda ls: ls[:5] + ls[6:], "E854", lambda ls: 6),
    "duplicated_line": (lambda ls: ls[:6] + ls[5:], "E854", lambda ls: 7),
    "swapped_lines": (lambda ls: ls[:5] + [ls[6], ls[5]] + ls[7:], "E854", lambda ls: 6),
    "changed_last_record": (lambda ls: ls[:-1] + [ls[-1].replace(b'"seq": ', b'"seq": 1')], "E854", lambda ls: len(ls)),
    "garbage_line": (lambda ls: ls[:4] + [b"\x1b[2J garbage \xff"] + ls[4:], "E854", lambda ls: 5),
    "mid_log_end": (_mid_end, "E854", lambda ls: len(ls) // 2 + 2),
    "unversioned": (_unversioned, "E855", lambda ls: 1),
    "other_format": (_other_format, "E855", lambda ls: 1),
    "empty": (lambda ls: [], "E854", lambda ls: 1),
    "forged_move": (_forged_move, "E854", lambda ls: _last_permit(ls) + 1),
}


def tampered(log: Path, name: str, out: Path) -> int:
    """Write ``log`` damaged as TAMPERS[name] says to ``out``; the line it should be refused at."""
    lines = log.read_bytes().split(b"\n")[:-1]
    change, _code, at = TAMPERS[name]
    new = change(lines)
    out.write_bytes(b"".join(x + b"\n" for x in new))
    return at(lines)
