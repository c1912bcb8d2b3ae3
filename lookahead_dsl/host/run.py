"""A whole host run: the fleet (fresh or resumed from a log), the server, the live view.

:func:`serve` is what ``lookahead serve`` runs; it returns a
:class:`ServeResult` when every robot is delivered or the run blocks.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass, field
from pathlib import PurePath
from statistics import median
from typing import Any, Callable

from ..diagnostics import Diagnostic, DiagnosticError
from ..semantics.model import Model
from .fleet import Fleet
from .journal import DURABLE, Journal, read_journal
from .server import PermitServer, Reporter, ServerOptions, Stats
from .view import LiveView


@dataclass
class ServeResult:
    """How a run ended, with the server's figures."""

    outcome: str  # "delivered" or "blocked"
    events_fired: int
    reason: str | None = None
    removed: tuple[int, ...] = ()
    stats: Stats = field(default_factory=Stats)

    def latency(self) -> tuple[float, float]:
        """(median, max) decision seconds after an event; (0, 0) when none."""
        xs = self.stats.latencies
        return (median(xs), max(xs)) if xs else (0.0, 0.0)


def start_record(model: Model, fleet: Fleet) -> dict[str, Any]:
    s = fleet.sup.settings
    path = PurePath(model.file)
    return {"kind": "start", "spec": path.name, "robots": sorted(fleet.slots),
            "settings": {"lookahead": s.n, "attitude": s.attitude, "reading": s.reading,
                         "choice": s.choice, "guard": s.guard}}


def resumed_fleet(model: Model, path: str, guard: str | None = None,
                  max_moving: int | None = None) -> tuple[Fleet, str | None]:
    """The fleet rebuilt from the durable records of log ``path``, and its end, if it ended."""
    records = read_journal(path)
    fleet = Fleet(model, guard=guard, max_moving=max_moving)
    starts = [r for r in records if r.get("kind") == "start"]
    if not starts or starts[0].get("robots") != sorted(fleet.slots):
        raise DiagnosticError(Diagnostic(
            "E851", f"{path} is not a run log of this spec (its robots differ)", None,
            "resume with the spec the run was started with"))
    ended = None
    for rec in records:
        if rec.get("kind") in DURABLE:
            if rec["kind"] == "end":
                ended = rec.get("outcome")
            fleet.replay(rec)
    return fleet, ended


async def serve(model: Model, options: ServerOptions, log: str | None = None,
                resume: str | None = None, view_port: int | None = None,
                report: Reporter | None = None, guard: str | None = None,
                started: Callable[[int, int | None], None] | None = None,
                max_moving: int | None = None) -> ServeResult:
    """Run the host until the run ends; ``started(port, view_port)`` once listening.

    ``guard`` overrides the spec's blocking guard (None: the spec's, or
    ``rescue`` when its lookahead line names none).

    ``max_moving`` caps the robots moving at once (1: one move at a time)."""
    if resume is not None:
        fleet, ended = resumed_fleet(model, resume, guard, max_moving)
        if ended is not None:
            _open_log(model, fleet, log, resume).close()
            return ServeResult(ended, fleet.fired, "the logged run had already ended")
    else:
        fleet = Fleet(model, guard=guard, max_moving=max_moving)
    server = PermitServer(fleet, Journal(None), options, report)
    view = None
    try:
        port = await server.listen()
        view_bound = None
        if view_port is not None:
            view = LiveView(lambda: _snapshot(server), options.host, view_port)
            try:
                view_bound = await view.start()
            except OSError as exc:
                raise OSError(exc.errno, f"the live view on {options.host}:{view_port}: "
                              f"{exc.strerror or exc}") from None
        # the log is opened once both ports are bound: a failed start keeps an old log
        server.journal = _open_log(model, fleet, log, resume)
        server.begin()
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
    return ServeResult(server.outcome or "stopped", fleet.fired, fleet.last_reason, removed, server.stats)


def _open_log(model: Model, fleet: Fleet, log: str | None, resume: str | None) -> Journal:
    """The run log: ``log`` made afresh with a start record, or, resuming,
    ``resume`` (or a fresh ``log``) continued with a resume record."""
    if resume is None:
        journal = Journal(log)
        journal.append(start_record(model, fleet))
        return journal
    journal = Journal(log or resume, fresh=(log is not None and log != resume))
    if journal.path is not None and log is not None and log != resume:
        journal.append(start_record(model, fleet))
    journal.append({"kind": "resume", "events": fleet.fired})
    return journal


def _snapshot(server: PermitServer) -> dict[str, Any]:
    snap = server.fleet.snapshot()
    snap["connected"] = sorted(server.sessions)
    snap["outcome"] = server.outcome
    return snap
