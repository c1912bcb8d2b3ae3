"""The permit server: asyncio, one task per connection, one fleet, one log.

Every message is handled to the end without an ``await`` in between (check,
log, apply, decide, send), so the fleet is never seen half changed, and a
report is in the log (flushed and synced) before it takes effect; a permit
is in the log before it is sent.  Robots are the clients (docs/protocol.md).

Faults: a connection that breaks the protocol gets ``error`` and is closed;
a message that is well formed but wrong (a duplicate, stale or out-of-order
report, a replayed permit) is logged and ignored.  A robot silent for three
heartbeat periods is sent ``stop`` and cut off; it keeps the cells it holds
and is waited for (``on_silence wait``) or removed, its cells becoming
obstacles (``remove``).  At most ``max_clients`` connections are open at
once, and each holds a bounded buffer, so hostile traffic cannot make the
server's memory grow.
"""

from __future__ import annotations

import asyncio
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from ..diagnostics import DiagnosticError
from . import protocol
from .fleet import Fleet, Permit
from .journal import Journal
from .links import LineLink, LinkClosed, MailboxLink
from .protocol import MAX_LINE, ProtocolError

Reporter = Callable[[dict[str, Any]], None]


@dataclass
class ServerOptions:
    """Where and how the server listens."""

    host: str = "127.0.0.1"
    port: int = 5050
    heartbeat: float = 1.0  # seconds; silence for 3 periods stops a robot
    on_silence: str = "wait"  # or "remove"
    transport: str = "tcp"  # "tcp", "bluetooth", or "mailbox-tcp" (mailbox frames over TCP)
    max_clients: int = 64


@dataclass(eq=False)
class Session:
    """One open connection (a robot once its hello is accepted)."""

    link: Any
    last_rx: float
    robot: int | None = None
    closing: bool = False


@dataclass
class Stats:
    """What the server counts while it runs."""

    latencies: list[float] = field(default_factory=list)  # seconds per decision after an event
    rejected: int = 0
    connections: int = 0
    refused_busy: int = 0


class PermitServer:
    """Serves permits for ``fleet``, logging to ``journal``; ``report`` sees each record."""

    def __init__(self, fleet: Fleet, journal: Journal, options: ServerOptions,
                 report: Reporter | None = None) -> None:
        self.fleet = fleet
        self.journal = journal
        self.options = options
        self.report = report or (lambda rec: None)
        self.sessions: dict[int, Session] = {}
        self.clients: set[Session] = set()
        self.last_seen: dict[int, float] = {}
        self.silent: set[int] = set()
        self.stats = Stats()
        self.outcome: str | None = None
        self.finished = asyncio.Event()
        self._servers: list[asyncio.AbstractServer] = []
        self._ticker: asyncio.Task | None = None
        self.port: int | None = None
        self._begun = asyncio.Event()  # set by begin(): connections wait for it

    # -- life cycle ---------------------------------------------------------------

    async def start(self) -> int:
        """Listen and begin; returns the port bound (useful with port 0)."""
        port = await self.listen()
        self.begin()
        return port

    async def listen(self) -> int:
        """Bind the robots' port, nothing more; returns the port bound."""
        o = self.options
        if o.transport == "bluetooth":
            from .mailbox import rfcomm_listener

            sock = rfcomm_listener(o.host)
            server = await asyncio.start_server(self._on_mailbox, sock=sock, limit=MAX_LINE)
            self.port = 1
        else:
            handler = self._on_mailbox if o.transport == "mailbox-tcp" else self._on_tcp
            server = await asyncio.start_server(handler, o.host, o.port, limit=MAX_LINE)
            self.port = server.sockets[0].getsockname()[1]
        self._servers.append(server)
        return self.port

    def begin(self) -> None:
        """Start the heartbeat and send the first permits (they are logged)."""
        self._ticker = asyncio.get_running_loop().create_task(self._tick())
        self._begun.set()
        self._dispatch(None)

    async def close(self) -> None:
        if self._ticker:
            self._ticker.cancel()
        for server in self._servers:
            server.close()
        for s in list(self.clients):
            s.link.close()
        for server in self._servers:
            try:
                await asyncio.wait_for(server.wait_closed(), 1.0)
            except asyncio.TimeoutError:
                pass

    def _crash(self, exc: Exception) -> None:
        self.fleet.last_reason = f"internal error: {type(exc).__name__}: {exc}"
        self._finish("error")

    def _finish(self, outcome: str) -> None:
        if self.outcome is None:
            self.outcome = outcome
            rec = {"kind": "end", "outcome": outcome, "events": self.fleet.fired}
            if outcome in ("blocked", "error") and self.fleet.last_reason:
                rec["reason"] = self.fleet.last_reason
            self._log(rec)
            self.finished.set()

    # -- connections ----------------------------------------------------------------

    async def _on_tcp(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            await self._serve(LineLink(reader, writer))
        except asyncio.CancelledError:  # the server is shutting down
            pass

    async def _on_mailbox(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            await self._serve(MailboxLink(reader, writer))
        except asyncio.CancelledError:
            pass

    async def _serve(self, link: Any) -> None:
        await self._begun.wait()  # nothing is logged before the log is open
        self.stats.connections += 1
        if len(self.clients) >= self.options.max_clients:
            self.stats.refused_busy += 1
            self.stats.rejected += 1
            self._log({"kind": "rejected", "robot": None, "reason": "server busy", "peer": link.peer})
            link.send(protocol.error("server busy"))
            link.close()
            return
        s = Session(link, time.monotonic())
        self.clients.add(s)
        try:
            while not s.closing and not link.closed:
                try:
                    msg = await link.receive()
                except ProtocolError as exc:
                    self._reject(s, exc.reason, fatal=True)
                    break
                except LinkClosed:
                    break
                self._received(s)
                if msg is None:
                    self._reject(s, "message type not for the host", fatal=s.robot is None)
                else:
                    try:
                        self._handle(s, msg)
                    except Exception as exc:  # a bug must end the run loudly, not a connection quietly
                        self._crash(exc)
                        raise
        finally:
            self._gone(s)

    def _received(self, s: Session) -> None:
        s.last_rx = time.monotonic()
        if s.robot is not None:
            self.last_seen[s.robot] = s.last_rx

    def _gone(self, s: Session) -> None:
        self.clients.discard(s)
        if s.robot is not None and self.sessions.get(s.robot) is s:
            del self.sessions[s.robot]
            self._log({"kind": "disconnect", "robot": s.robot})
        s.link.close()

    # -- messages ---------------------------------------------------------------------

    def _handle(self, s: Session, msg: dict[str, Any]) -> None:
        kind = msg["type"]
        if kind == "hello":
            self._hello(s, msg)
        elif s.robot is None:
            if kind != "heartbeat":
                self._reject(s, "hello first", fatal=True)
        elif kind == "ack":
            self._ack(s, s.robot, msg["seq"])
        elif kind == "done":
            self._done(s, s.robot, msg["seq"], msg["cell"])
        elif kind == "fault":
            self._fault(s, s.robot, msg["seq"], msg["reason"])

    def _hello(self, s: Session, msg: dict[str, Any]) -> None:
        rid, fleet = msg["robot"], self.fleet
        why = None
        if s.robot is not None and s.robot != rid:
            why = "one robot per connection"
        elif not fleet.known(rid):
            why = "unknown robot"
        elif not fleet.token_ok(rid, msg["token"]):
            why = "bad token"
        elif self.sessions.get(rid) not in (None, s):
            why = "robot already connected"
        elif fleet.slots[rid].status == "removed":
            why = "robot removed from the run"
        elif msg["last_seq"] > fleet.slots[rid].issued:
            why = "seq ahead of host"
        if why:
            self._reject(s, why, fatal=True, robot=rid if fleet.known(rid) else None)
            return
        slot = fleet.slots[rid]
        self._log({"kind": "hello", "robot": rid, "cell": msg["cell"], "last_seq": msg["last_seq"],
                   "moving": msg["moving"]})
        s.robot = rid
        self.sessions[rid] = s
        self._received(s)
        self.silent.discard(rid)
        s.link.send(protocol.welcome(rid, slot.issued, fleet.cell(rid), slot.heading, slot.finished))
        s.link.send(protocol.resume(slot.issued))
        p = slot.outstanding
        if p is not None and msg["last_seq"] < p.seq:
            s.link.send(p.message())
        self._dispatch(None)

    def _ack(self, s: Session, rid: int, seq: int) -> None:
        why = self.fleet.check_ack(rid, seq)
        if why:
            self._reject(s, why, fatal=False)
            return
        self._log({"kind": "ack", "robot": rid, "seq": seq})
        self.fleet.apply_ack(rid, seq)

    def _done(self, s: Session, rid: int, seq: int, cell: int) -> None:
        why = self.fleet.check_done(rid, seq, cell)
        if why:
            self._reject(s, why, fatal=False)
            return
        p = self.fleet.slots[rid].outstanding
        assert p is not None
        self._log({"kind": "done", "robot": rid, "seq": seq, "cell": cell, "event": p.event,
                   "count": self.fleet.fired + 1})
        self.fleet.apply_done(rid, seq)
        self._dispatch(rid)

    def _fault(self, s: Session, rid: int, seq: int, reason: str) -> None:
        why = self.fleet.check_fault(rid, seq)
        if why:
            self._reject(s, why, fatal=False)
            return
        self._log({"kind": "fault", "robot": rid, "seq": seq, "reason": reason})
        if self.fleet.apply_fault(rid, seq, reason) == "failed":
            self._cut_off(rid, "robot failed: " + reason)
        self._dispatch(rid)

    def _reject(self, s: Session, reason: str, fatal: bool, robot: int | None = None) -> None:
        self.stats.rejected += 1
        self._log({"kind": "rejected", "robot": s.robot if s.robot is not None else robot,
                   "reason": reason[:120], "peer": s.link.peer})
        if fatal:
            s.link.send(protocol.error(reason))
            s.closing = True
            s.link.close()

    def _cut_off(self, rid: int, reason: str) -> None:
        s = self.sessions.pop(rid, None)
        if s is not None:
            s.link.send(protocol.stop())
            s.link.send(protocol.error(reason))
            s.closing = True
            s.link.close()

    def _log(self, rec: dict[str, Any]) -> None:
        self.journal.append(rec)
        self.report(rec)

    # -- decisions --------------------------------------------------------------------

    def ready(self) -> set[int]:
        return {rid for rid in self.sessions if rid not in self.silent}

    def _dispatch(self, after: int | None) -> None:
        """Apply due changes, send every permit that may go now, detect the end."""
        if self.outcome is not None:
            return
        t0 = time.perf_counter()
        fleet = self.fleet
        for _ in range(len(fleet.changes.todo) + 1):
            if not fleet.change_ready():
                break
            self._log({"kind": "change", "count": fleet.fired})
            try:
                what = fleet.apply_changes()
            except DiagnosticError as exc:
                what = ("a change could not be applied: " + "; ".join(d.message for d in exc.diagnostics),)
            self.report({"kind": "changed", "what": list(what)})
            for rid, slot in fleet.slots.items():
                if slot.status == "removed":
                    self._cut_off(rid, "robot removed from the run")
        for p in fleet.propose(self.ready()):
            self._send_permit(p)
        if after is not None:
            self.stats.latencies.append(time.perf_counter() - t0)
        outcome = fleet.outcome()
        if outcome is not None:
            self._finish(outcome)

    def _send_permit(self, p: Permit) -> None:
        self._log(p.record())
        self.fleet.issue(p)
        self.sessions[p.robot].link.send(p.message())

    # -- heartbeats and silence -------------------------------------------------------

    async def _tick(self) -> None:
        period = self.options.heartbeat
        last = time.monotonic()
        while True:
            await asyncio.sleep(period / 4)
            now = time.monotonic()
            self._forgive_stall(now - last - period / 4)
            last = now
            for s in list(self.clients):
                if now - s.last_rx > 3 * period:
                    self._session_silent(s)
                elif now - s.link.last_tx >= period:
                    s.link.send(protocol.heartbeat())
            for rid, seen in list(self.last_seen.items()):
                if rid not in self.sessions and rid not in self.silent and now - seen > 3 * period:
                    self._robot_silent(rid)

    def _forgive_stall(self, stall: float) -> None:
        """Time the server spent not listening (a long decision) is nobody's silence."""
        if stall <= 0.01:
            return
        for s in self.clients:
            s.last_rx += stall
        for rid in self.last_seen:
            self.last_seen[rid] += stall

    def _session_silent(self, s: Session) -> None:
        if s.robot is None:
            self._reject(s, "silent before hello", fatal=True)
            return
        s.link.send(protocol.stop())
        s.closing = True
        s.link.close()
        self._gone(s)
        self._robot_silent(s.robot)

    def _robot_silent(self, rid: int) -> None:
        slot = self.fleet.slots[rid]
        if slot.status != "active" or self.outcome is not None:
            return
        self.silent.add(rid)
        if rid in self.fleet.state and self.fleet.state[rid] in self.fleet.sup.robot_model(rid).automaton.marked:
            return  # delivered: nothing to stop
        self._log({"kind": "silent", "robot": rid, "cell": self.fleet.cell(rid),
                   "then": self.options.on_silence})
        if self.options.on_silence == "remove":
            cells = sorted(c for c in self.fleet.held_by(rid) if not self.fleet.exempt(c))
            self._log({"kind": "remove", "robot": rid, "cells": cells})
            self.fleet.remove(rid, cells)
            self._dispatch(None)
