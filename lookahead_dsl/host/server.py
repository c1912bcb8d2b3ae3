"""The permit server: asyncio, one task per connection, one fleet, one log.

Every message is handled to the end without an ``await`` in between (check,
log, apply, decide), so the fleet is never seen half changed.  What the
server sends or closes waits in the :class:`~.outbox.Outbox` until the log's
batch that holds the records it depends on is written and synced (once per
turn of the event loop: a group commit); a permit never leaves before its
record is durable.  Robots are the clients (docs/protocol.md).

Faults: a connection that breaks the protocol gets ``error`` and is closed;
a message that is well formed but wrong (a duplicate, stale or out-of-order
report, a replayed permit) is logged and ignored.  A connection that has not
said a valid ``hello`` within ``hello_timeout`` is closed, and connections
still without one share the places the connected robots do not hold (the
oldest is closed to make room), so anonymous clients cannot keep a robot out.  A robot
silent for three heartbeat periods is sent ``stop`` and cut off; it keeps
the cells it holds and is waited for (``on_silence wait``) or removed, its
cells becoming obstacles (``remove``).  When the log cannot be written, the
server stops permitting, sends every robot ``stop``, writes nothing more and
ends with outcome ``error`` (:attr:`PermitServer.log_failure`).
"""

from __future__ import annotations

import asyncio
import time
from typing import Any, Callable

from ..diagnostics import DiagnosticError
from . import protocol
from .fleet import Fleet, Permit
from .journal import Journal, Record
from .links import LineLink, Link, LinkClosed, MailboxLink
from .outbox import Outbox
from .protocol import MAX_LINE, HostMessage, ProtocolError
from .recency import Recency
from .rejections import RejectionCounter, peer_address
from .sessions import Ready, ServerOptions, Session, Stats

Reporter = Callable[[Record], None]
SPARE_CLIENTS = 64  # places for connections that have not said hello yet, by default
STALE_PERIODS = 1.5  # a robot's session silent this many periods may be replaced by a new hello


class PermitServer:
    """Serves permits for ``fleet``, logging to ``journal``; ``report`` sees each record."""

    def __init__(self, fleet: Fleet, journal: Journal, options: ServerOptions, report: Reporter | None = None) -> None:
        self.fleet = fleet
        self.outbox = Outbox(journal, self._log_failed)
        self.options = options
        self.report = report or (lambda rec: None)
        self.sessions: dict[int, Session] = {}
        self.clients: set[Session] = set()
        # What the heartbeat check reads, stalest first (each tick costs what expired):
        self.anonymous: Recency[Session] = Recency()  # without a hello yet, by when opened
        self.heard: Recency[Session] = Recency()  # robots' sessions, by their last message
        self.told: Recency[Session] = Recency()  # robots' sessions, by the last message sent
        self.last_seen: Recency[int] = Recency()  # robots, by their last message
        self.silent: set[int] = set()
        self.stats = Stats()
        self.rejections = RejectionCounter()
        self.outcome: str | None = None
        self.finished = asyncio.Event()
        self._servers: list[asyncio.AbstractServer] = []
        self._ticker: asyncio.Task | None = None
        self.port: int | None = None
        self._begun = asyncio.Event()  # set by begin(): connections wait for it

    @property
    def journal(self) -> Journal:
        return self.outbox.journal

    @journal.setter
    def journal(self, journal: Journal) -> None:
        self.outbox.journal = journal

    @property
    def log_failure(self) -> OSError | None:
        """Why the log could not be written (the run stopped there), or None."""
        return self.outbox.failure

    @property
    def max_clients(self) -> int:
        return self.options.max_clients or len(self.fleet.slots) + SPARE_CLIENTS

    @property
    def spare(self) -> int:
        """Places for connections without a hello: what the connected robots do
        not hold.  A fleet connecting at once fits (each robot is anonymous until
        its hello), and the total stays within ``max_clients``."""
        return max(1, self.max_clients - len(self.sessions))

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

    def begin(self, resumed: bool = False) -> None:
        """Start the heartbeat and send the first permits (they are logged).
        ``resumed``: the robots of the run were seen before, so a robot that
        never comes back falls silent like one that went quiet."""
        now = time.monotonic()
        if resumed:
            for rid, slot in self.fleet.slots.items():
                if slot.status == "active":
                    self.last_seen.touch(rid, now)
        self._ticker = asyncio.get_running_loop().create_task(self._tick())
        self._begun.set()
        self._dispatch(None)

    async def close(self) -> None:
        if self._ticker:
            self._ticker.cancel()
        for server in self._servers:
            server.close()
        if self.log_failure is None:
            self._summarise(time.monotonic(), everything=True)
            self.outbox.commit()
        self.stats.syncs = self.outbox.syncs
        for s in list(self.clients):
            s.link.close()
        for server in self._servers:
            try:
                await asyncio.wait_for(server.wait_closed(), 1.0)
            except TimeoutError:
                pass

    def _crash(self, exc: Exception) -> None:
        self.fleet.last_reason = f"internal error: {type(exc).__name__}: {exc}"
        self._finish("error")

    def _finish(self, outcome: str) -> None:
        if self.outcome is None:
            self.outcome = outcome
            self._summarise(time.monotonic(), everything=True)
            fields: dict[str, Any] = {"outcome": outcome, "events": self.fleet.fired}
            if outcome in ("blocked", "error") and self.fleet.last_reason:
                fields["reason"] = self.fleet.last_reason
            self._log(Record.make("end", **fields))
            self.outbox.later(self.finished.set)  # once the end record is durable

    # -- the log and the outbox -----------------------------------------------------

    def _log(self, rec: Record) -> None:
        self.report(self.journal.append(rec))
        self.outbox.schedule()

    def _send(self, link: Link, msg: HostMessage) -> None:
        self.outbox.later(lambda: link.send(msg))

    def _close(self, link: Link) -> None:
        self.outbox.later(link.close)

    def _log_failed(self, exc: OSError) -> None:
        """The log cannot be written: nothing waiting left, every robot is stopped."""
        self.outcome = self.outcome or "error"
        self.fleet.last_reason = f"cannot write the run log: {exc.strerror or exc}"
        for s in list(self.clients):
            s.link.send(protocol.stop())
            s.link.send(protocol.error("the host cannot write its log"))
            s.closing = True
            self._forget(s)
            s.link.close()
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

    async def _serve(self, link: Link) -> None:
        await self._begun.wait()  # nothing is logged before the log is open
        s = self._admit(link)
        try:
            while not s.closing and not link.closed and self.log_failure is None:
                try:
                    msg = await link.receive()
                except ProtocolError as exc:
                    self._reject(s, exc.reason, fatal=True)
                    break
                except LinkClosed:
                    break
                if s.closing:  # closed (made room for another) while the line was on its way
                    break
                self._received(s)
                if msg is None:
                    self._reject(s, "message type not for the host", fatal=s.robot is None)
                elif self.log_failure is None:
                    try:
                        self._handle(s, msg)
                    except Exception as exc:  # a bug must end the run loudly, not a connection quietly
                        self._crash(exc)
                        raise
        finally:
            self._gone(s)

    def _admit(self, link: Link) -> Session:
        """A session for a new connection; when the places for connections without
        a hello are taken, the oldest of them is closed to make room."""
        self.stats.connections += 1
        now = time.monotonic()
        while len(self.anonymous) >= self.spare:
            oldest = self.anonymous.oldest()
            self.stats.refused_busy += 1
            self._reject(oldest, "server busy", fatal=True)
            self.anonymous.discard(oldest)
        s = Session(link)
        self.clients.add(s)
        self.anonymous.touch(s, now)
        if self.log_failure is not None:
            s.closing = True
            self._forget(s)
            link.send(protocol.error("the host cannot write its log"))
            link.close()
        return s

    def _received(self, s: Session) -> None:
        if s.robot is not None:
            now = time.monotonic()
            self.heard.touch(s, now)
            self.last_seen.touch(s.robot, now)

    def _forget(self, s: Session) -> None:
        """``s`` is no longer watched for silence nor sent heartbeats."""
        self.anonymous.discard(s)
        self.heard.discard(s)
        self.told.discard(s)
        s.link.on_sent = None

    def _gone(self, s: Session) -> None:
        self.clients.discard(s)
        self._forget(s)
        if s.robot is not None and self.sessions.get(s.robot) is s:
            del self.sessions[s.robot]
            self._log(Record.make("disconnect", robot=s.robot))
        self._close(s.link)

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

    def _refusal(self, s: Session, msg: dict[str, Any]) -> str | None:
        """Why the hello ``msg`` on ``s`` is refused, or None."""
        rid, fleet = msg["robot"], self.fleet
        other = self.sessions.get(rid)
        if s.robot is not None and s.robot != rid:
            return "one robot per connection"
        if not fleet.known(rid):
            return "unknown robot"
        if not fleet.token_ok(rid, msg["token"]):
            return "bad token"
        if other not in (None, s) and not self._stale(other):
            return "robot already connected"
        if fleet.slots[rid].status == "removed":
            return "robot removed from the run"
        if msg["last_seq"] > fleet.slots[rid].issued:
            return "seq ahead of host"
        return None

    def _stale(self, s: Session) -> bool:
        """A robot's session that has heard nothing for longer than the robot's
        heartbeat allows: its link is dead though not yet seen to be."""
        heard = self.heard.get(s)
        return heard is None or time.monotonic() - heard > STALE_PERIODS * self.options.heartbeat

    def _hello(self, s: Session, msg: dict[str, Any]) -> None:
        rid, fleet = msg["robot"], self.fleet
        why = self._refusal(s, msg)
        if why:
            self._reject(s, why, fatal=True, claimed=rid)
            return
        old = self.sessions.get(rid)
        if old not in (None, s):
            self._replace(old)
        slot = fleet.slots[rid]
        self._log(Record.make("hello", robot=rid, cell=msg["cell"], last_seq=msg["last_seq"], moving=msg["moving"]))
        s.robot = rid
        self.sessions[rid] = s
        self.anonymous.discard(s)
        self._received(s)
        self.told.touch(s, time.monotonic())
        s.link.on_sent = lambda at: self.told.touch(s, at)
        self.silent.discard(rid)
        fleet.wake(rid)
        self._send(s.link, protocol.welcome(rid, slot.issued, fleet.cell(rid), slot.heading, slot.finished))
        self._send(s.link, protocol.resume(slot.issued))
        p = slot.outstanding
        if p is not None and msg["last_seq"] < p.seq:
            self._send(s.link, p.message())
        self._dispatch(None)

    def _replace(self, old: Session) -> None:
        """A robot's stale session gives way to its new hello."""
        assert old.robot is not None
        del self.sessions[old.robot]
        self._log(Record.make("disconnect", robot=old.robot, why="replaced by a new connection"))
        self._send(old.link, protocol.error("replaced by a new connection"))
        old.closing = True
        self._forget(old)
        self._close(old.link)

    def _ack(self, s: Session, rid: int, seq: int) -> None:
        why = self.fleet.check_ack(rid, seq)
        if why:
            self._reject(s, why, fatal=False)
            return
        self._log(Record.make("ack", robot=rid, seq=seq))
        self.fleet.apply_ack(rid, seq)

    def _done(self, s: Session, rid: int, seq: int, cell: int) -> None:
        began = self._clocks()
        why = self.fleet.check_done(rid, seq, cell)
        if why:
            self._reject(s, why, fatal=False)
            return
        p = self.fleet.slots[rid].outstanding
        assert p is not None
        self._log(Record.make("done", robot=rid, seq=seq, cell=cell, event=p.event, count=self.fleet.fired + 1))
        self.fleet.apply_done(rid, seq)
        self._dispatch(rid, began)

    def _fault(self, s: Session, rid: int, seq: int, reason: str) -> None:
        began = self._clocks()
        why = self.fleet.check_fault(rid, seq)
        if why:
            self._reject(s, why, fatal=False)
            return
        self._log(Record.make("fault", robot=rid, seq=seq, reason=reason[: protocol.MAX_REASON]))
        if self.fleet.apply_fault(rid, seq, reason) == "failed":
            self._cut_off(rid, "robot failed: " + reason)
        self._dispatch(rid, began)

    def _reject(self, s: Session, reason: str, fatal: bool, claimed: int | None = None) -> None:
        """Log (or count, see :mod:`.rejections`) a rejection; ``fatal`` closes the connection.
        ``claimed``: the robot a refused hello named."""
        self.stats.rejected += 1
        reason = reason[: protocol.MAX_REASON]
        if self.rejections.note((peer_address(s.link.peer), s.robot), reason, time.monotonic()):
            extra = {"claimed": claimed} if claimed is not None else {}
            self._log(Record.make("rejected", robot=s.robot, reason=reason, peer=s.link.peer, **extra))
        if fatal:
            self._send(s.link, protocol.error(reason))
            s.closing = True
            self._forget(s)
            self._close(s.link)

    def _summarise(self, now: float, everything: bool = False) -> None:
        for summary in self.rejections.due(now, everything):
            address, robot = summary.peer
            self._log(
                Record.make("rejections", peer=address, robot=robot, counts=summary.counts, seconds=summary.seconds)
            )

    def _cut_off(self, rid: int, reason: str) -> None:
        s = self.sessions.pop(rid, None)
        if s is not None:
            self._send(s.link, protocol.stop())
            self._send(s.link, protocol.error(reason))
            s.closing = True
            self._forget(s)
            self._close(s.link)

    # -- decisions --------------------------------------------------------------------

    def ready(self) -> Ready:
        """The robots that may be sent a permit: connected and not silent."""
        return Ready(self.sessions, self.silent)

    def _clocks(self) -> tuple[float, float, float]:
        """(CPU, wall, supervisor) seconds so far.  The CPU clock is a system call,
        which a loaded machine may hold up: it is read outside the wall interval."""
        cpu = time.thread_time()
        return cpu, time.perf_counter(), self.fleet.rule.supervisor_seconds

    def _dispatch(self, after: int | None, began: tuple[float, float, float] | None = None) -> None:
        """Apply due changes, send every permit that may go now, detect the end.
        ``after``: the robot whose ``done`` (read at ``began``: :meth:`_clocks`) led here."""
        if self.outcome is not None:
            return
        fleet = self.fleet
        for _ in range(len(fleet.changes.todo) + 1):
            if not fleet.change_ready():
                break
            self._log(Record.make("change", count=fleet.fired))
            try:
                what = fleet.apply_changes()
            except DiagnosticError as exc:
                what = ("a change could not be applied: " + "; ".join(d.message for d in exc.diagnostics),)
            self.report(Record("changed", {"what": list(what)}))
            for rid, slot in fleet.slots.items():
                if slot.status == "removed":
                    self._cut_off(rid, "robot removed from the run")
        for p in fleet.propose(self.ready()):
            self._send_permit(p, None if began is None else began[1])
        if after is not None and began is not None:
            wall, cpu = time.perf_counter(), time.thread_time()
            self.stats.latencies.append(wall - began[1])
            self.stats.cpu.append(cpu - began[0])
            self.stats.supervisor.append(fleet.rule.supervisor_seconds - began[2])
            self.stats.moving.append(len(fleet.moving))
        outcome = fleet.outcome()
        if outcome is not None:
            self._finish(outcome)

    def _send_permit(self, p: Permit, received: float | None) -> None:
        self._log(p.record())
        self.fleet.issue(p)
        link, msg = self.sessions[p.robot].link, p.message()
        if received is None:
            self._send(link, msg)
            return

        def send() -> None:
            link.send(msg)
            self.stats.to_permit.append(time.perf_counter() - received)

        self.outbox.later(send)

    # -- heartbeats and silence -------------------------------------------------------

    async def _tick(self) -> None:
        period = self.options.heartbeat
        last = time.monotonic()
        while True:
            await asyncio.sleep(period / 4)
            now = time.monotonic()
            self._forgive_stall(now - last - period / 4)
            last = now
            self._check_silence(now)
            self._summarise(now)

    def _check_silence(self, now: float) -> None:
        """Close what is silent, beat what is quiet; costs what expired, not what is open."""
        period = self.options.heartbeat
        for s in self.anonymous.before(now - self.options.hello_timeout):
            self._reject(s, "no hello in time", fatal=True)
        for s in self.heard.before(now - 3 * period):
            self._session_silent(s)
        for s in self.told.before(now - period):
            self.told.touch(s, now)
            self._send(s.link, protocol.heartbeat())
        for rid in self.last_seen.before(now - 3 * period):
            self.last_seen.discard(rid)
            if rid not in self.sessions and rid not in self.silent:
                self._robot_silent(rid)

    def _forgive_stall(self, stall: float) -> None:
        """Time the server spent not listening (a long decision) is nobody's silence."""
        if stall > 0.01:
            for watched in (self.anonymous, self.heard, self.last_seen):
                watched.forgive(stall)

    def _session_silent(self, s: Session) -> None:
        assert s.robot is not None
        self._send(s.link, protocol.stop())
        s.closing = True
        self._gone(s)
        self._robot_silent(s.robot)

    def _robot_silent(self, rid: int) -> None:
        slot = self.fleet.slots[rid]
        if slot.status != "active" or self.outcome is not None:
            return
        self.silent.add(rid)
        if rid in self.fleet.state and self.fleet.state[rid] in self.fleet.sup.robot_model(rid).automaton.marked:
            return  # delivered: nothing to stop
        self._log(Record.make("silent", robot=rid, cell=self.fleet.cell(rid), then=self.options.on_silence))
        if self.options.on_silence == "remove":
            cells = sorted(c for c in self.fleet.held_by(rid) if not self.fleet.exempt(c))
            self._log(Record.make("remove", robot=rid, cells=cells))
            self.fleet.remove(rid, cells)
            self._dispatch(None)
