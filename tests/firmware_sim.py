"""Running generated EV3 programs under the fake pybricks, against a small
test host that speaks docs/protocol.md over loopback."""

from __future__ import annotations

import json
import math
import os
import socket
import struct
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from lookahead_dsl.semantics.model import MOVES

FAKES = Path(__file__).resolve().parent / "fakes"


@dataclass
class Script:
    """What the test host does with one robot."""

    robot: int
    moves: list  # (from, to, dir) in order; permit seq i+1 is moves[i]
    event_base: dict = field(default_factory=lambda: {"north": 1, "east": 3, "south": 5, "west": 7})
    drop_after_ack: set = field(default_factory=set)  # seqs: close the link mid-move
    duplicate_after_done: set = field(default_factory=set)  # seqs: send the permit again
    duplicate_after_ack: set = field(default_factory=set)
    finally_send: list = field(default_factory=list)  # extra permits after the script
    token: str = ""
    record: dict | None = None  # the host's record sent in welcome: cell, heading, last_seq


class ScriptedHost:
    """A permit server for one robot (TCP JSON lines, or mailbox frames)."""

    def __init__(self, script: Script, mailbox: bool = False, heartbeat_s: float = 0.05):
        self.script = script
        self.mailbox = mailbox
        self.heartbeat_s = heartbeat_s
        self.listener = socket.socket()
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(4)
        self.port = self.listener.getsockname()[1]
        self.received: list[dict] = []  # every message from the robot, in order
        self.hellos: list[dict] = []
        self.done: dict[int, dict] = {}  # seq -> first done
        self.done_count: dict[int, int] = {}
        self.faults: list[dict] = []
        self.offset = script.record["last_seq"] if script.record else 0
        self.issued = self.offset  # highest seq sent
        self.connections = 0
        self.finished = threading.Event()
        self.n_out = 0
        self.gaps = 0
        self.errors: list[str] = []
        self._stop = False
        self._pending_extra = list(script.finally_send)
        self.trace: Path | None = None  # the robot's trace file, if any
        self.trace_at_hello: list = []  # its last record when each hello came
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    # -- wire ------------------------------------------------------------------
    def _send(self, conn, msg):
        if self.mailbox:
            self.n_out += 1
            msg = dict(msg, n=self.n_out)
            payload = json.dumps(msg).encode() + b"\0"
            name = f"robot{self.script.robot}".encode() + b"\0"
            body = struct.pack("<HBBB", 1, 0x81, 0x9E, len(name)) + name
            body += struct.pack("<H", len(payload)) + payload
            conn.sendall(struct.pack("<H", len(body)) + body)
            time.sleep(0.02)  # the robot's mailbox keeps only the latest value
        else:
            conn.sendall((json.dumps(msg) + "\n").encode())

    def _messages(self, buf: bytearray):
        """Complete messages in buf (removed from it)."""
        out = []
        while True:
            if self.mailbox:
                if len(buf) < 2:
                    break
                (size,) = struct.unpack("<H", buf[:2])
                if len(buf) < 2 + size:
                    break
                frame = bytes(buf[2 : 2 + size])
                del buf[: 2 + size]
                counter, kind, cmd, name_len = struct.unpack("<HBBB", frame[:5])
                name = frame[5 : 5 + name_len]
                (plen,) = struct.unpack("<H", frame[5 + name_len : 7 + name_len])
                payload = frame[7 + name_len : 7 + name_len + plen]
                if (
                    (kind, cmd) != (0x81, 0x9E)
                    or name != f"robot{self.script.robot}".encode() + b"\0"
                    or not payload.endswith(b"\0")
                    or len(frame) != 7 + name_len + plen
                ):
                    self.errors.append(f"bad mailbox frame {frame!r}")
                out.append(json.loads(payload[:-1].decode()))
            else:
                end = buf.find(b"\n")
                if end < 0:
                    break
                line = bytes(buf[:end])
                del buf[: end + 1]
                if len(line) >= 4096:
                    self.errors.append("line too long")
                out.append(json.loads(line.decode()))
        return out

    # -- protocol --------------------------------------------------------------
    def _permit(self, seq):
        a, b, d = self.script.moves[seq - 1 - self.offset]
        event = 10 * self.script.robot + self.script.event_base[d]
        return {"type": "permit", "seq": seq, "event": event, "dir": d, "from": a, "to": b}

    def _next(self, conn):
        if self.issued - self.offset < len(self.script.moves):
            self.issued += 1
            self._send(conn, self._permit(self.issued))
        elif self._pending_extra:
            self.issued += 1
            extra = dict(self._pending_extra.pop(0), seq=self.issued)
            self._send(conn, extra)
        else:
            self.finished.set()

    def _handle(self, conn, msg) -> bool:
        """False: close this connection now."""
        self.received.append(msg)
        kind = msg.get("type")
        if kind == "hello":
            self.hellos.append(msg)
            if self.trace is not None:
                records = read_trace(self.trace)
                self.trace_at_hello.append(records[-1] if records else None)
            if msg.get("token") != self.script.token:
                self._send(conn, {"type": "error", "reason": "bad token"})
                return False
            welcome = {"type": "welcome", "robot": self.script.robot, "seq": self.issued}
            welcome.update(self.script.record or {})
            self._send(conn, welcome)
            if self.issued > msg["last_seq"] and self.issued not in self.done and self.issued > self.offset:
                self._send(conn, self._permit(self.issued))
            elif self.issued == self.offset:
                self._next(conn)
        elif kind == "ack":
            seq = msg["seq"]
            if seq in self.script.duplicate_after_ack:
                self.script.duplicate_after_ack.discard(seq)
                self._send(conn, self._permit(seq))
            if seq in self.script.drop_after_ack:
                self.script.drop_after_ack.discard(seq)
                time.sleep(0.03)
                return False
        elif kind == "done":
            seq = msg["seq"]
            self.done_count[seq] = self.done_count.get(seq, 0) + 1
            if seq in self.done:
                return True  # a repeat: already recorded
            self.done[seq] = msg
            if seq in self.script.duplicate_after_done:
                self.script.duplicate_after_done.discard(seq)
                self._send(conn, self._permit(seq))
            if seq == self.issued:
                self._next(conn)
        elif kind == "fault":
            self.faults.append(msg)
            self._next(conn)
        if "n" in msg and self.mailbox:
            pass
        return True

    def _serve(self):
        self.listener.settimeout(0.05)
        while not self._stop:
            try:
                conn, _ = self.listener.accept()
            except OSError:
                continue
            self.connections += 1
            self._talk(conn)

    def _talk(self, conn):
        conn.settimeout(0.01)
        buf = bytearray()
        last_beat = time.monotonic()
        try:
            while not self._stop:
                if time.monotonic() - last_beat > self.heartbeat_s:
                    self._send(conn, {"type": "heartbeat"})
                    last_beat = time.monotonic()
                try:
                    data = conn.recv(4096)
                except TimeoutError:
                    continue
                if not data:
                    return
                buf += data
                for msg in self._messages(buf):
                    if not self._handle(conn, msg):
                        return
        except OSError:
            return
        finally:
            conn.close()

    def close(self):
        self._stop = True
        self.thread.join(timeout=2)
        self.listener.close()


def start_robot(program: Path, world: dict, trace: Path) -> subprocess.Popen:
    """Run one generated program under the fake pybricks."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(FAKES)
    env["FAKE_EV3"] = json.dumps(dict(world, trace=str(trace)))
    return subprocess.Popen(
        [sys.executable, str(program)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def read_trace(trace: Path) -> list[dict]:
    if not trace.exists():
        return []
    return [json.loads(line) for line in trace.read_text(encoding="utf-8").splitlines() if line]


def stop_robot(proc: subprocess.Popen) -> tuple[str, str]:
    if proc.poll() is None:
        proc.kill()
    out, err = proc.communicate(timeout=10)
    return out, err


# -- geometry and trace checks ---------------------------------------------------
def cell_xy(wh, task, cell: int, cell_mm: float, parking="north", delivery="south") -> tuple[float, float]:
    """Floor position of a cell's intersection; waiting and delivery are the
    spots one cell to the parking side of the start and to the delivery side
    of the goal."""
    if cell == wh.waiting:
        (r, c), (dr, dc) = wh.coords(task.start), MOVES[parking]
    elif cell == wh.delivery_cell:
        (r, c), (dr, dc) = wh.coords(task.goal), MOVES[delivery]
    else:
        (r, c), (dr, dc) = wh.coords(cell), (0, 0)
    return (c + dc) * cell_mm, (r + dr) * cell_mm


HEADING_DEG = {"north": 0.0, "east": 90.0, "south": 180.0, "west": 270.0}


def angle_error(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


def check_trace(
    records, wh, task, moves, cell_mm=300.0, tol_mm=20.0, tol_deg=8.0, parking="north", delivery="south"
) -> dict:
    """The robot stopped (and rested) on exactly the expected intersections, in order, facing
    the move's direction; it turned only on intersections; never backwards.
    Returns the worst errors seen."""
    problems = [r for r in records if r["kind"] in ("back", "backwards", "timeout")]
    assert not problems, problems[:3]
    expected = [moves[0][0]] + [b for _, b, _ in moves]
    headings = [moves[0][2]] + [d for _, _, d in moves]
    points = {c: cell_xy(wh, task, c, cell_mm, parking, delivery) for c in expected}
    worst = {"mm": 0.0, "deg": 0.0}
    visited = []  # (cell, heading at rest)
    for rec in records:
        if rec["kind"] not in ("start", "stop", "rest", "turn"):
            continue
        cell, dist = min(((c, math.dist(p, (rec["x"], rec["y"]))) for c, p in points.items()), key=lambda item: item[1])
        assert dist <= tol_mm, f"{rec['kind']} {dist:.1f} mm from the nearest expected cell: {rec}"
        worst["mm"] = max(worst["mm"], dist)
        if rec["kind"] == "turn":
            continue
        if not visited or visited[-1][0] != cell:
            visited.append((cell, rec["h"]))  # the heading on arrival
    assert [c for c, _ in visited] == expected, f"rested on {[c for c, _ in visited]}, expected {expected}"
    for (cell, h), want in zip(visited, headings):
        err = angle_error(h, HEADING_DEG[want])
        assert err <= tol_deg, f"at {cell} heading {h}, expected {want}"
        worst["deg"] = max(worst["deg"], err)
    return worst
