"""Light simulated robots (asyncio) that speak docs/protocol.md, for host tests and benchmarks.

A :class:`SimRobot` connects, says hello, and carries out each permit by
waiting ``move_s`` before reporting ``done``; it keeps its last seq and cell
across reconnections, as the firmware does.  ``hold`` makes it stop after
that many moves (it stays connected and silent about further permits) until
``release`` (a :class:`threading.Event`) is set, if given: then it goes on
with the permit it held back.
"""

from __future__ import annotations

import asyncio
import json
import threading
from dataclasses import dataclass, field
from typing import Any


@dataclass
class SimRobot:
    robot: int
    port: int
    token: str = ""
    move_s: float = 0.02
    host: str = "127.0.0.1"
    hold: int | None = None
    cell: int = 0
    heading: str = "south"
    last_seq: int = 0
    moves: list = field(default_factory=list)  # (seq, from, to)
    delivered: bool = False
    delivery: int = 71
    release: threading.Event | None = None
    held: dict[str, Any] | None = None  # a permit held back (``hold``)

    async def run(self, stop: asyncio.Event) -> None:
        """Connect (again after a loss) until ``stop``; a delivered robot stays
        connected (and comes back), as a robot whose ``done`` may have been lost."""
        while not stop.is_set():
            try:
                reader, writer = await asyncio.open_connection(self.host, self.port)
            except OSError:
                await asyncio.sleep(0.05)
                continue
            try:
                await self._talk(reader, writer, stop)
            except (ConnectionError, OSError, asyncio.IncompleteReadError):
                pass
            finally:
                writer.close()
            await asyncio.sleep(0.05)

    beat_s: float = 0.1  # send a heartbeat after this long without sending

    def _send(self, writer, msg) -> None:
        writer.write((json.dumps(msg) + "\n").encode())
        self._last_tx = asyncio.get_running_loop().time()

    async def _talk(self, reader, writer, stop) -> None:
        self._send(
            writer,
            {
                "type": "hello",
                "robot": self.robot,
                "token": self.token,
                "cell": self.cell,
                "heading": self.heading,
                "last_seq": self.last_seq,
                "moving": False,
            },
        )
        loop = asyncio.get_running_loop()
        while not stop.is_set():
            if loop.time() - self._last_tx >= self.beat_s:
                self._send(writer, {"type": "heartbeat"})
            if self.held is not None and self.release is not None and self.release.is_set():
                msg, self.held = self.held, None
                await self._permit(writer, msg)
            try:
                line = await asyncio.wait_for(reader.readline(), self.beat_s)
            except TimeoutError:
                continue
            if not line:
                return
            msg = json.loads(line)
            kind = msg["type"]
            if kind == "error":
                return
            if kind == "welcome" and self.last_seq:
                self._send(writer, {"type": "done", "seq": self.last_seq, "cell": self.cell})
            elif kind == "permit":
                await self._permit(writer, msg)

    async def _permit(self, writer, msg) -> None:
        seq = msg["seq"]
        if seq <= self.last_seq:
            self._send(writer, {"type": "ack", "seq": seq})
            return
        if (
            self.hold is not None
            and len(self.moves) >= self.hold
            and not (self.release is not None and self.release.is_set())
        ):
            self.held = msg
            return
        self.last_seq = seq
        self._send(writer, {"type": "ack", "seq": seq})
        await asyncio.sleep(self.move_s)
        self.cell, self.heading = msg["to"], msg["dir"]
        self.moves.append((seq, msg["from"], msg["to"]))
        self._send(writer, {"type": "done", "seq": seq, "cell": self.cell})
        if self.cell == self.delivery:
            await writer.drain()
            self.delivered = True


class RobotThread:
    """Simulated robots on their own event loop in a thread (for tests that run
    `lookahead serve` as a child process)."""

    def __init__(self, robots: list[SimRobot]) -> None:
        import threading

        self.robots = robots
        self.stop = threading.Event()
        self.thread = threading.Thread(target=lambda: asyncio.run(self._main()), daemon=True)
        self.thread.start()

    async def _main(self) -> None:
        flag = asyncio.Event()
        tasks = [asyncio.create_task(r.run(flag)) for r in self.robots]
        while not self.stop.is_set() and not all(t.done() for t in tasks):
            await asyncio.sleep(0.05)
        flag.set()
        await asyncio.gather(*tasks, return_exceptions=True)

    def close(self) -> None:
        self.stop.set()
        self.thread.join(10)


class Raw:
    """A hand-driven protocol client."""

    def __init__(self, reader, writer):
        self.reader, self.writer = reader, writer

    @classmethod
    async def open(cls, port):
        return cls(*await asyncio.open_connection("127.0.0.1", port))

    def send(self, **msg):
        self.writer.write((json.dumps(msg) + "\n").encode())

    async def expect(self, kind, timeout=5.0):
        """The next message of type ``kind`` (skipping heartbeats); None at the end."""
        while True:
            line = await asyncio.wait_for(self.reader.readline(), timeout)
            if not line:
                return None
            msg = json.loads(line)
            if msg["type"] == kind:
                return msg
            if msg["type"] not in ("heartbeat", "resume") and kind != "any":
                raise AssertionError(f"expected {kind}, got {msg}")

    async def messages(self, timeout=30.0):
        """The types of the messages until the host closes the connection (heartbeats left out)."""
        types = []
        while line := await asyncio.wait_for(self.reader.readline(), timeout):
            kind = json.loads(line)["type"]
            if kind != "heartbeat":
                types.append(kind)
        return types

    def close(self):
        self.writer.close()


async def started(model, tmp_path, **opts):
    """``serve`` in this event loop with the test heartbeat, logging to tmp_path/run.jsonl;
    (its task, its port) once it listens."""
    from lookahead_dsl.host import ServerOptions, serve

    ready = asyncio.Event()
    ports = {}

    def on_start(port, view):
        ports["port"] = port
        ready.set()

    options = ServerOptions(port=0, heartbeat=opts.pop("heartbeat", 0.2), **opts)
    task = asyncio.create_task(serve(model, options, log=str(tmp_path / "run.jsonl"), started=on_start))
    await asyncio.wait_for(ready.wait(), 10)
    return task, ports["port"]


def run(coro):
    """Run ``coro`` with a guard against a hang."""
    return asyncio.run(asyncio.wait_for(coro, 60))
