"""A whole host run: the fleet (fresh or resumed from a log), the server, the live view.

:func:`serve` is what ``lookahead serve`` runs; it returns a
:class:`ServeResult` when every robot is delivered, the run blocks, or the
log cannot be written.  ``--resume`` (:func:`resumed_fleet`) verifies the
log line by line (its hash chain, the spec's hash, and that each record fits
the run replayed so far) and refuses a damaged one naming the line.
"""

from __future__ import annotations

import asyncio
import math
import signal
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path, PurePath
from statistics import median
from typing import Callable, Iterator

from ..diagnostics import Diagnostic, DiagnosticError, Span
from ..semantics.model import Model
from .fleet import Fleet, Snapshot
from .journal import FORMAT, Journal, LogDamage, Record, iter_journal, spec_hash
from .server import PermitServer, Reporter, ServerOptions, Stats
from .view import LiveView


@dataclass
class ServeResult:
    """How a run ended, with the server's figures."""

    outcome: str  # "delivered", "blocked", or "error" (a bug, or the log could not be written)
    events_fired: int
    reason: str | None = None
    removed: tuple[int, ...] = ()
    stats: Stats = field(default_factory=Stats)
    log_failure: OSError | None = None  # why the log could not be written; the run stopped there

    def latency(self) -> tuple[float, float]:
        """(median, max) decision seconds after an event; (0, 0) when none."""
        xs = self.stats.latencies
        return (median(xs), max(xs)) if xs else (0.0, 0.0)

    def latency_p99(self) -> float:
        """The 99th percentile of the decision seconds after an event (nearest
        rank); 0 when none."""
        return percentile(self.stats.latencies, 0.99)

    def host_share(self) -> list[float]:
        """The decision seconds after each event spent outside the supervisor:
        what the host itself adds (checks, the log, choosing whom to tell)."""
        st = self.stats
        return [max(0.0, a - b) for a, b in zip(st.latencies, st.supervisor)]


def percentile(xs: list[float], q: float) -> float:
    """The ``q`` quantile of ``xs`` by nearest rank (0 for no values)."""
    if not xs:
        return 0.0
    ordered = sorted(xs)
    return ordered[min(len(ordered) - 1, max(0, math.ceil(q * len(ordered)) - 1))]


def start_record(model: Model, fleet: Fleet) -> Record:
    s = fleet.sup.settings
    return Record.make(
        "start",
        format=FORMAT,
        spec=PurePath(model.file).name,
        spec_hash=spec_hash(model),
        robots=sorted(fleet.slots),
        settings={"lookahead": s.n, "attitude": s.attitude, "reading": s.reading, "choice": s.choice, "guard": s.guard},
    )


@dataclass
class Resumed:
    """A run rebuilt from its log: the fleet, the outcome if the run had ended,
    the log's last record and the bytes of its whole lines."""

    fleet: Fleet
    ended: str | None
    last: Record
    data: bytes


DAMAGED_HINT = (
    "the log is not as the host wrote it; resume from a copy made before it was changed, "
    "or start a new run with --log NEW.jsonl"
)


def resumed_fleet(model: Model, path: str, guard: str | None = None, max_moving: int | None = None) -> Resumed:
    """The fleet rebuilt from the durable records of log ``path``, verified line by
    line (:class:`DiagnosticError` E851, E854, E855 naming the line at fault)."""
    data = Path(path).read_bytes()
    try:
        records = list(iter_journal(data))
    except LogDamage as exc:
        code, hint = (
            ("E855", "this version cannot resume it; finish the run with the version that wrote it, or start a new run")
            if exc.unversioned
            else ("E854", DAMAGED_HINT)
        )
        raise DiagnosticError(Diagnostic(code, exc.message, Span(path, exc.line, exc.col), hint)) from None
    if not records:
        raise DiagnosticError(
            Diagnostic(
                "E854",
                f"the log `{path}` holds no record",
                Span(path, 1, 1),
                "give the --log file of the interrupted run",
            )
        )
    fleet = Fleet(model, guard=guard, max_moving=max_moving)
    _check_start(records[0], model, fleet, path)
    ended = None
    for rec in records:
        if rec.kind == "end":
            ended = rec["outcome"]
        if rec.durable:
            why = fleet.replay(rec)
            if why is not None:
                raise DiagnosticError(
                    Diagnostic(
                        "E854",
                        f"record {rec.index} does not fit the run: {why}",
                        Span(path, rec.index, 1),
                        DAMAGED_HINT,
                    )
                )
    return Resumed(fleet, ended, records[-1], data[: data.rfind(b"\n") + 1])


def _check_start(start: Record, model: Model, fleet: Fleet, path: str) -> None:
    line = Path(path).read_bytes().split(b"\n", 1)[0]
    if start["robots"] != sorted(fleet.slots):
        why = f"its robots are {start['robots']}, the spec's {sorted(fleet.slots)}"
    elif start["spec_hash"] != spec_hash(model):
        why = f"the spec differs from `{start['spec']}` as the run was started (its hash, `spec_hash`)"
    else:
        return
    col = line.find(b'"spec_hash"') + 1 or 1
    raise DiagnosticError(
        Diagnostic(
            "E851",
            f"`{path}` is not a run log of this spec: {why}",
            Span(path, 1, col),
            "resume with the spec the run was started with (its host block and comments may differ)",
        )
    )


async def serve(
    model: Model,
    options: ServerOptions,
    log: str | None = None,
    resume: str | None = None,
    view_port: int | None = None,
    report: Reporter | None = None,
    guard: str | None = None,
    started: Callable[[int, int | None], None] | None = None,
    max_moving: int | None = None,
) -> ServeResult:
    """Run the host until the run ends; ``started(port, view_port)`` once listening.

    ``guard`` overrides the spec's blocking guard (None: the spec's, or
    ``rescue`` when its lookahead line names none).

    ``max_moving`` caps the robots moving at once (1: one move at a time)."""
    resumed = None
    if resume is not None:
        resumed = resumed_fleet(model, resume, guard, max_moving)
        fleet = resumed.fleet
        if resumed.ended is not None:
            return ServeResult(resumed.ended, fleet.fired, "the logged run had already ended")
    else:
        fleet = Fleet(model, guard=guard, max_moving=max_moving)
    server = PermitServer(fleet, Journal(None), options, report)
    view = None
    try:
        port = await server.listen()
        view_bound = None
        if view_port is not None:
            view = LiveView(lambda: _snapshot(server), options.host, view_port)
            view_bound = await _start_view(view, options.host, view_port)
        # the log is opened once both ports are bound: a failed start keeps an old log
        server.journal = _open_log(model, fleet, log, resume, resumed)
        with _interrupt_stops(server):  # from before the port is announced
            server.begin(resumed=resumed is not None)
            if started:
                started(port, view_bound)
            await server.finished.wait()
        await asyncio.sleep(0.2)  # let the last replies reach the robots
    finally:
        await server.close()
        if view is not None:
            await view.close()
        server.journal.close()
    removed = tuple(sorted(r for r, s in fleet.slots.items() if s.status == "removed"))
    failure = server.log_failure or server.journal.failed
    return ServeResult(server.outcome or "stopped", fleet.fired, fleet.last_reason, removed, server.stats, failure)


@contextmanager
def _interrupt_stops(server: PermitServer) -> Iterator[None]:
    """While the run goes on, SIGINT and SIGTERM end it with outcome ``stopped``:
    no ``end`` record is written, so ``--resume`` continues the run from its log.
    (Only where the loop can take signals: the main thread on POSIX.)"""
    loop = asyncio.get_running_loop()
    taken = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, server.finished.set)
            taken.append(sig)
        except (ValueError, RuntimeError, NotImplementedError):
            pass
    try:
        yield
    finally:
        for sig in taken:
            loop.remove_signal_handler(sig)


async def _start_view(view: LiveView, host: str, port: int) -> int:
    try:
        return await view.start()
    except OSError as exc:
        raise OSError(exc.errno, f"the live view on {host}:{port}: {exc.strerror or exc}") from None


def _open_log(model: Model, fleet: Fleet, log: str | None, resume: str | None, resumed: Resumed | None) -> Journal:
    """The run log: ``log`` made afresh with a start record, or, resuming, the log
    ``resume`` continued (or a fresh ``log`` holding its records) with a resume record."""
    if resumed is None or resume is None:
        journal = Journal(log)
        journal.append(start_record(model, fleet))
        journal.commit()
        return journal
    if log is not None and Path(log).resolve() != Path(resume).resolve():
        journal = Journal(log)
        journal.adopt(resumed.data, resumed.last)
    else:
        journal = Journal(resume, fresh=False, after=resumed.last)
    journal.append(Record.make("resume", events=fleet.fired))
    journal.commit()
    return journal


def _snapshot(server: PermitServer) -> Snapshot:
    snap = server.fleet.snapshot()
    snap["connected"] = sorted(server.sessions)
    snap["outcome"] = server.outcome
    return snap
