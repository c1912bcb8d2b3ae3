"""Many simulated robots in one asyncio loop, speaking docs/protocol.md over loopback TCP.

Unlike :class:`host_clients.SimRobot` (one task polling its socket per robot),
a :class:`SimFleet` costs nothing while a robot waits: each connection has one
reader task blocked on its socket, a move is a timer (``loop.call_later``)
that reports ``done`` after ``move_s``, and one task sends the heartbeats of
every robot that has sent nothing for a period (docs/protocol.md §4; checked
four times a period, so a quiet robot beats every 1 to 1.25 periods).  So a thousand robots fit in
one process beside the host on a small machine.  :func:`serve_fleet` runs
`lookahead serve` as a child process with such a fleet and checks its log.

Each robot connects, says ``hello``, acknowledges a permit and reports it
``done`` at its ``to`` after ``move_s``; a permit it has already accepted is
acknowledged again, never run twice.  After a lost connection or an ``error``
(a fleet connecting at once may be told ``server busy``) it comes back as
docs/protocol.md §5 says: ``hello`` with its last seq, then ``done`` again.
What each robot saw is kept in :class:`RobotState` (its moves, the errors).
"""

from __future__ import annotations

import asyncio
import json
import re
import resource
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from fleet_log_check import LogCheck, check_log


def raise_descriptor_limit(needed: int) -> int:
    """Raise this process's soft limit of open files towards ``needed`` (up to the
    hard limit; children inherit it); returns the soft limit now in force."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = needed if hard == resource.RLIM_INFINITY else min(needed, hard)
    if soft != resource.RLIM_INFINITY and soft < want:
        resource.setrlimit(resource.RLIMIT_NOFILE, (want, hard))
        soft = want
    return soft


@dataclass
class RobotState:
    robot: int
    cell: int = 0
    heading: str = "south"
    last_seq: int = 0
    moves: list = field(default_factory=list)  # (seq, from, to)
    error: str | None = None  # the error that ended the last connection
    errors: list = field(default_factory=list)  # every error the host sent
    moving: bool = False
    delivered: bool = False
    writer: asyncio.StreamWriter | None = None
    last_tx: float = 0.0


class SimFleet:
    """``robots`` simulated robots for the host at ``port`` (see the module docstring)."""

    def __init__(
        self,
        robots: list[int],
        port: int,
        delivery: int,
        move_s: float = 0.05,
        heartbeat: float = 1.0,
        host: str = "127.0.0.1",
        reconnect_s: float = 5.0,
    ) -> None:
        self.robots = {r: RobotState(r) for r in robots}
        self.port, self.host, self.delivery = port, host, delivery
        self.move_s, self.heartbeat = move_s, heartbeat
        self.reconnect_s = reconnect_s
        self.stopping = asyncio.Event()

    async def run(self, stop: asyncio.Event) -> None:
        """Connect every robot and serve its permits until ``stop``."""
        self.stopping = stop
        readers = [asyncio.create_task(self._robot(s)) for s in self.robots.values()]
        beats = asyncio.create_task(self._beat(stop))
        await stop.wait()
        beats.cancel()
        for s in self.robots.values():
            if s.writer is not None:
                s.writer.close()
        for task in readers:
            task.cancel()
        await asyncio.gather(*readers, beats, return_exceptions=True)

    def _send(self, s: RobotState, msg: dict) -> None:
        assert s.writer is not None
        if not s.writer.is_closing():
            s.writer.write((json.dumps(msg) + "\n").encode())
            s.last_tx = asyncio.get_running_loop().time()

    async def _robot(self, s: RobotState) -> None:
        """Robot ``s``'s connections: after a loss or an ``error`` it comes back
        (protocol §5: no sooner than ``reconnect_s`` after an error)."""
        while not self.stopping.is_set():
            try:
                reader, s.writer = await asyncio.open_connection(self.host, self.port, limit=8192)
            except OSError:
                await asyncio.sleep(1.0)
                continue
            await self._talk(s, reader)
            if not self.stopping.is_set():
                await asyncio.sleep(self.reconnect_s if s.error else 1.0)

    async def _talk(self, s: RobotState, reader: asyncio.StreamReader) -> None:
        assert s.writer is not None
        s.error = None
        self._send(
            s,
            {
                "type": "hello",
                "robot": s.robot,
                "token": "",
                "cell": s.cell,
                "heading": s.heading,
                "last_seq": s.last_seq,
                "moving": s.moving,
            },
        )
        try:
            async for line in reader:
                msg = json.loads(line)
                if msg["type"] == "error":
                    s.error = msg["reason"]
                    s.errors.append(s.error)
                    break
                if msg["type"] == "welcome" and s.last_seq and not s.moving:
                    self._send(s, {"type": "done", "seq": s.last_seq, "cell": s.cell})
                elif msg["type"] == "permit":
                    self._permit(s, msg)
        except (ConnectionError, OSError):
            pass
        finally:
            s.writer.close()

    def _permit(self, s: RobotState, msg: dict) -> None:
        seq = msg["seq"]
        self._send(s, {"type": "ack", "seq": seq})
        if seq <= s.last_seq:
            return
        s.last_seq, s.moving = seq, True
        asyncio.get_running_loop().call_later(self.move_s, self._arrive, s, msg)

    def _arrive(self, s: RobotState, msg: dict) -> None:
        s.cell, s.heading, s.moving = msg["to"], msg["dir"], False
        s.moves.append((msg["seq"], msg["from"], msg["to"]))
        s.delivered = s.cell == self.delivery
        self._send(s, {"type": "done", "seq": msg["seq"], "cell": s.cell})

    async def _beat(self, stop: asyncio.Event) -> None:
        loop = asyncio.get_running_loop()
        while not stop.is_set():
            await asyncio.sleep(self.heartbeat / 4)
            now = loop.time()
            for s in self.robots.values():
                if s.writer is not None and now - s.last_tx >= self.heartbeat:  # protocol §4
                    self._send(s, {"type": "heartbeat"})


# -- a whole run: `lookahead serve` as a child process and a simulated fleet -----------

SUMMARY = re.compile(
    r"^(\w+): (\d+) events fired; decision latency median ([\d.]+) ms, "
    r"p99 ([\d.]+) ms, max ([\d.]+) ms(?: \(outside the supervisor: "
    r"p99 ([\d.]+) ms, max ([\d.]+) ms; CPU time p50 ([\d.]+) ms, p99 ([\d.]+) ms\))?"
    r"(?:; from a done to its permits sent p50 ([\d.]+) ms, p99 ([\d.]+) ms)?"
)


@dataclass
class FleetRun:
    """What :func:`serve_fleet` saw: the server's last line and its figures, the
    log checked (:mod:`fleet_log_check`), the robots that reached the delivery."""

    robots: int
    summary: str
    figures: tuple[float, ...]  # ms: p50, p99, max; outside the supervisor p99, max; CPU p50, p99;
    # then (when printed) a done to its permits sent p50, p99
    log: LogCheck
    delivered: int
    setup_s: float  # from starting the server until it listens
    wall_s: float  # from then until it exits
    peak_rss: int  # bytes, the server's
    errors: dict  # reason -> how many times the host sent a robot that error


def peak_rss(pid: int) -> int | None:
    """The peak resident size of process ``pid`` so far (Linux), or None."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


async def serve_fleet(
    spec: Path,
    model,
    log: Path,
    move_s: float = 0.05,
    heartbeat: float = 1.0,
    timeout: float = 600.0,
    profile: Path | None = None,
) -> FleetRun:
    """`lookahead serve SPEC` on loopback (port 0, logging to ``log``) with one simulated
    robot per robot of ``model`` (its loaded spec), until the server exits or ``timeout``."""
    wh = model.warehouse
    ids = [r.id for r in model.robots]
    raise_descriptor_limit(2 * len(ids) + 256)
    t0 = time.perf_counter()
    proc = await asyncio.create_subprocess_exec(
        sys.executable,
        *(("-m", "cProfile", "-o", str(profile)) if profile else ()),
        "-m",
        "lookahead_dsl",
        "serve",
        str(spec),
        "--port",
        "0",
        "--log",
        str(log),
        "--quiet",
        "--heartbeat",
        str(heartbeat),
        stdout=asyncio.subprocess.PIPE,
        stderr=asyncio.subprocess.DEVNULL,
        cwd=spec.parent,
    )
    assert proc.stdout is not None
    first = (await proc.stdout.readline()).decode()
    port = re.search(r":(\d+) \(", first)
    if port is None:
        await proc.wait()
        raise RuntimeError(f"the server did not start: {first!r}")
    setup = time.perf_counter() - t0
    stop = asyncio.Event()
    sim = SimFleet(ids, int(port.group(1)), wh.delivery_cell, move_s=move_s, heartbeat=heartbeat)
    robots = asyncio.create_task(sim.run(stop))
    rss, t1 = 0, time.perf_counter()
    rest = asyncio.create_task(proc.stdout.read())
    while not rest.done() and time.perf_counter() - t1 < timeout:
        rss = max(rss, peak_rss(proc.pid) or 0)
        await asyncio.wait([rest], timeout=0.2)
    if not rest.done():  # interrupted: it prints its figures (and writes its profile)
        proc.send_signal(signal.SIGINT)
        await asyncio.wait([rest], timeout=120)
        if not rest.done():
            proc.kill()
    out = (await rest).decode().strip()
    wall = time.perf_counter() - t1
    await proc.wait()
    stop.set()
    await robots
    summary = out.splitlines()[-1] if out else f"stopped after {timeout:.0f} s"
    m = SUMMARY.match(summary)
    figures = tuple(float(g) for g in m.groups()[2:] if g is not None) if m else ()
    checked = check_log(log, wh.cols, wh.waiting, wh.delivery_cell)
    delivered = sum(1 for s in sim.robots.values() if s.delivered)
    errors: dict = {}
    for s in sim.robots.values():
        for why in s.errors:
            errors[why] = errors.get(why, 0) + 1
    return FleetRun(len(ids), summary, figures, checked, delivered, setup, wall, rss, errors)
