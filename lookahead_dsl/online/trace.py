"""The typed trace of a run: a header, one record per decision, periodic
snapshots of every robot's cell, and an end record.

A run of 1,000 robots makes about 82,000 events; a trace that held every
robot's cell at every step would hold 82 million numbers.  This trace holds,
per decision, only the robot that moved, its cells before and after, the tick
(when robots move at once), the seconds the decision took and the sizes of
the local supervisors (one short tuple, never their product), and every
``snapshot_every`` events the cells of all robots, so that a reader can seek
without replaying from the start.  :class:`TraceBuilder` is what a run loop
calls once per decision: it keeps one cell per robot and, when given a
``sink``, writes each record as it is made (memory per event, not per robot
per event).

The file form is JSON lines (docs/online.md, "Event traces"): the header
line first, then the records in order, the end record last::

    {"trace": "lookahead-events", "version": 1, "spec": "sha256:…", "robots": [1, 2], ...}
    {"snapshot": 0, "robots": [1, 2], "cells": [0, 0]}
    {"event": 0, "label": 11, "robot": 1, "from": 0, "to": 4, "seconds": 0.0012, "sizes": [9]}
    {"end": "delivered", "events": 14, "robots": [1, 2], "cells": [99, 99]}

The record of a small run may also carry what the replay shows per step
(``supervisor_states``, ``window_states``, ``enabled``, ``note``,
``changes``); a fleet-size run leaves them out.  The run JSON of
``lookahead run --json`` (:meth:`~.run.Run.to_json`) converts to the same
type, one snapshot per step wherever the cells jump; the one reader of both
file forms is :mod:`lookahead_dsl.export.trace_read` (with the file readers,
whose diagnostics are the files family's).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from typing import Any, Callable, Iterator, Mapping, NotRequired, Sequence, TypedDict

FORMAT = "lookahead-events"
VERSION = 1
SNAPSHOT_EVERY = 1000
OUTCOMES = ("delivered", "blocked", "stopped")

Scalar = str | int | float | bool | None


@dataclass(frozen=True)
class Header:
    """What a trace is of: the spec (a hash of its text), the robots at the
    start with their cells, and the run's settings."""

    robots: tuple[int, ...]
    start: tuple[int, ...]  # one cell per robot
    settings: tuple[tuple[str, Scalar], ...] = ()
    spec_hash: str = ""
    snapshot_every: int = SNAPSHOT_EVERY
    version: int = VERSION

    def settings_dict(self) -> dict[str, Scalar]:
        return dict(self.settings)


@dataclass(frozen=True)
class Event:
    """One decision and what it fired (``label`` None: nothing fired)."""

    index: int  # the decision's number, from 0
    label: int | None = None
    robot: int | None = None  # the robot that moved (None: nothing fired, or not recorded)
    source: int | None = None  # its cell before the event
    target: int | None = None  # and after
    tick: int | None = None  # when robots move at once: the tick the move belongs to
    seconds: float | None = None  # the decision's time (None: left out)
    sizes: tuple[int, ...] = ()  # |SUP| of each local supervisor (group) of the decision
    supervisor_states: int | None = None  # |SUP(q)| of the whole decision, when it has one
    window_states: tuple[int, ...] = ()
    enabled: tuple[int, ...] | None = None  # gamma(q), when recorded
    note: str | None = None
    changes: tuple[str, ...] = ()


@dataclass(frozen=True)
class Snapshot:
    """Every robot's cell before decision ``index``."""

    index: int
    robots: tuple[int, ...]
    cells: tuple[int, ...]


@dataclass(frozen=True)
class End:
    """How the run ended, and where every robot was then."""

    outcome: str  # one of OUTCOMES
    events: int  # events fired
    robots: tuple[int, ...]
    cells: tuple[int, ...]
    reason: str | None = None
    robots_involved: tuple[int, ...] = ()


@dataclass(frozen=True)
class Trace:
    """A whole run: header, decisions in order, snapshots (the first at
    decision 0), the end."""

    header: Header
    events: tuple[Event, ...]
    snapshots: tuple[Snapshot, ...]
    end: End

    @property
    def events_fired(self) -> int:
        return sum(1 for e in self.events if e.label is not None)

    @property
    def max_supervisor_states(self) -> int:
        """The largest |SUP(q)| of a decision (the largest local supervisor
        when decisions record no whole size)."""
        return max(
            (e.supervisor_states if e.supervisor_states is not None else max(e.sizes, default=0) for e in self.events),
            default=0,
        )

    def states(self) -> Iterator[tuple[tuple[int, ...], tuple[int, ...]]]:
        """(robots, cells) before each decision, in order: the last snapshot
        with the moves since applied."""
        snaps = {s.index: s for s in self.snapshots}
        robots, cells = self.header.robots, list(self.header.start)
        where = {r: k for k, r in enumerate(robots)}
        for e in self.events:
            snap = snaps.get(e.index)
            if snap is not None:
                robots, cells = snap.robots, list(snap.cells)
                where = {r: k for k, r in enumerate(robots)}
            yield robots, tuple(cells)
            if e.robot is not None and e.target is not None and e.robot in where:
                cells[where[e.robot]] = e.target


class TraceBuilder:
    """Builds a :class:`Trace` one decision at a time.

    It keeps each robot's current cell and takes a snapshot before the
    first decision and every ``header.snapshot_every`` decisions.  With a
    ``sink`` each record's JSON line is passed to it as soon as it is made;
    with ``keep=False`` the records are not kept (:meth:`end` then returns a
    trace without events, for runs written straight to a file).
    """

    def __init__(self, header: Header, sink: Callable[[str], None] | None = None, keep: bool = True):
        if len(header.robots) != len(header.start):
            raise ValueError(f"{len(header.robots)} robots but {len(header.start)} start cells")
        self.header = header
        self._sink = sink
        self._keep = keep
        self._events: list[Event] = []
        self._snapshots: list[Snapshot] = []
        self._count = 0
        self._fired = 0
        self._robots = header.robots
        self._cells = list(header.start)
        self._where = {r: k for k, r in enumerate(header.robots)}
        self._emit(header_json(header))
        self._snapshot()

    @property
    def robots(self) -> tuple[int, ...]:
        return self._robots

    @property
    def cells(self) -> tuple[int, ...]:
        """Every robot's current cell (a copy: per robot, so not per event)."""
        return tuple(self._cells)

    def cell_of(self, robot: int) -> int:
        return self._cells[self._where[robot]]

    def reset(self, robots: Sequence[int], cells: Sequence[int]) -> None:
        """The state jumped (a robot arrived or failed, the run skipped to a
        change): a snapshot of the new state before the next decision."""
        if len(robots) != len(cells):
            raise ValueError(f"{len(robots)} robots but {len(cells)} cells")
        self._robots, self._cells = tuple(robots), list(cells)
        self._where = {r: k for k, r in enumerate(self._robots)}
        if self._snapshots and self._snapshots[-1].index == self._count:
            self._snapshots.pop()
        self._snapshot()

    def event(
        self, label: int | None = None, robot: int | None = None, target: int | None = None, **detail: Any
    ) -> Event:
        """Record decision number ``len(events)``: robot ``robot`` fired
        ``label`` and moved to ``target`` (``source`` is its current cell);
        ``detail``: the other :class:`Event` fields (seconds, sizes, tick, ...)."""
        if (
            self._count
            and self._count % self.header.snapshot_every == 0
            and (not self._snapshots or self._snapshots[-1].index != self._count)
        ):
            self._snapshot()
        source = None
        if robot is not None:
            if robot not in self._where:
                raise ValueError(f"robot {robot} is not in the run")
            source = self.cell_of(robot)
            if target is not None:
                self._cells[self._where[robot]] = target
        e = Event(self._count, label=label, robot=robot, source=source, target=target, **detail)
        self._count += 1
        self._fired += label is not None
        if self._keep:
            self._events.append(e)
        self._emit(event_json(e))
        return e

    def end(
        self,
        outcome: str,
        reason: str | None = None,
        robots_involved: Sequence[int] = (),
        robots: Sequence[int] | None = None,
        cells: Sequence[int] | None = None,
    ) -> Trace:
        """The end record (the robots and cells: the builder's own unless
        given) and the whole trace."""
        if outcome not in OUTCOMES:
            raise ValueError(f"outcome {outcome!r} is not one of {OUTCOMES}")
        robots = tuple(robots) if robots is not None else self._robots
        cells = tuple(cells) if cells is not None else tuple(self._cells)
        end = End(outcome, self._fired, robots, cells, reason, tuple(robots_involved))
        self._emit(end_json(end))
        return Trace(self.header, tuple(self._events), tuple(self._snapshots), end)

    def _snapshot(self) -> None:
        snap = Snapshot(self._count, self._robots, tuple(self._cells))
        self._snapshots.append(snap)
        self._emit(snapshot_json(snap))

    def _emit(self, record: HeaderRecord | EventRecord | SnapshotRecord | EndRecord) -> None:
        if self._sink is not None:
            self._sink(json.dumps(record, ensure_ascii=False, separators=(", ", ": ")) + "\n")


# --- JSON records ----------------------------------------------------------------------
# The lines of the file, typed: the writer below makes them from the dataclasses
# and the readers (export/trace_read.py, once a line is checked) turn them back
# with the ``*_of`` functions, so a field renamed on either side is a type error.


class HeaderRecord(TypedDict):
    trace: str
    version: int
    spec: str
    robots: list[int]
    start: list[int]
    snapshot_every: int
    settings: NotRequired[dict[str, Scalar]]


EventRecord = TypedDict(
    "EventRecord",
    {
        "event": int,
        "label": NotRequired[int],
        "robot": NotRequired[int],
        "from": NotRequired[int],
        "to": NotRequired[int],
        "tick": NotRequired[int],
        "seconds": NotRequired[float],
        "sizes": NotRequired[list[int]],
        "supervisor_states": NotRequired[int],
        "window_states": NotRequired[list[int]],
        "enabled": NotRequired[list[int]],
        "changes": NotRequired[list[str]],
        "note": NotRequired[str],
    },
)


class SnapshotRecord(TypedDict):
    snapshot: int
    robots: list[int]
    cells: list[int]


class EndRecord(TypedDict):
    end: str
    events: int
    robots: list[int]
    cells: list[int]
    reason: NotRequired[str]
    robots_involved: NotRequired[list[int]]


# The run JSON of ``lookahead run --json`` (:meth:`.run.Run.to_json`), one object.
class StepRecord(TypedDict):
    state: list[int]
    robots: list[int]
    window_states: list[int]
    supervisor_states: int
    enabled: list[int]
    fired: int | None
    group_supervisor_states: NotRequired[list[int]]
    note: NotRequired[str]
    changes: NotRequired[list[str]]
    seconds: NotRequired[float]


class RunRecord(TypedDict):
    outcome: str
    robots: list[int]
    steps: list[StepRecord]
    final_state: list[int]
    max_supervisor_states: int
    events_fired: int
    settings: NotRequired[dict[str, Scalar]]
    reason: NotRequired[str]
    robots_involved: NotRequired[list[int]]
    seconds: NotRequired[dict[str, float]]


def header_json(h: Header) -> HeaderRecord:
    return {
        "trace": FORMAT,
        "version": h.version,
        "spec": h.spec_hash,
        "robots": list(h.robots),
        "start": list(h.start),
        "snapshot_every": h.snapshot_every,
        "settings": dict(h.settings),
    }


def header_of(rec: HeaderRecord) -> Header:
    return Header(
        robots=tuple(rec["robots"]),
        start=tuple(rec["start"]),
        settings=tuple(rec.get("settings", {}).items()),
        spec_hash=rec["spec"],
        snapshot_every=rec["snapshot_every"],
        version=rec["version"],
    )


def event_json(e: Event) -> EventRecord:
    out: EventRecord = {"event": e.index}
    if e.label is not None:
        out["label"] = e.label
    if e.robot is not None:
        out["robot"] = e.robot
    if e.source is not None:
        out["from"] = e.source
    if e.target is not None:
        out["to"] = e.target
    if e.tick is not None:
        out["tick"] = e.tick
    if e.seconds is not None:
        out["seconds"] = round(e.seconds, 6)
    if e.sizes:
        out["sizes"] = list(e.sizes)
    if e.supervisor_states is not None:
        out["supervisor_states"] = e.supervisor_states
    if e.window_states:
        out["window_states"] = list(e.window_states)
    if e.enabled is not None:
        out["enabled"] = list(e.enabled)
    if e.changes:
        out["changes"] = list(e.changes)
    if e.note:
        out["note"] = e.note
    return out


def event_of(rec: EventRecord) -> Event:
    enabled = rec.get("enabled")
    return Event(
        index=rec["event"],
        label=rec.get("label"),
        robot=rec.get("robot"),
        source=rec.get("from"),
        target=rec.get("to"),
        tick=rec.get("tick"),
        seconds=rec.get("seconds"),
        sizes=tuple(rec.get("sizes", ())),
        supervisor_states=rec.get("supervisor_states"),
        window_states=tuple(rec.get("window_states", ())),
        enabled=tuple(enabled) if enabled is not None else None,
        note=rec.get("note"),
        changes=tuple(rec.get("changes", ())),
    )


def snapshot_json(s: Snapshot) -> SnapshotRecord:
    return {"snapshot": s.index, "robots": list(s.robots), "cells": list(s.cells)}


def snapshot_of(rec: SnapshotRecord) -> Snapshot:
    return Snapshot(index=rec["snapshot"], robots=tuple(rec["robots"]), cells=tuple(rec["cells"]))


def end_json(end: End) -> EndRecord:
    out: EndRecord = {"end": end.outcome, "events": end.events, "robots": list(end.robots), "cells": list(end.cells)}
    if end.reason:
        out["reason"] = end.reason
        out["robots_involved"] = list(end.robots_involved)
    return out


def end_of(rec: EndRecord) -> End:
    return End(
        outcome=rec["end"],
        events=rec["events"],
        robots=tuple(rec["robots"]),
        cells=tuple(rec["cells"]),
        reason=rec.get("reason"),
        robots_involved=tuple(rec.get("robots_involved", ())),
    )


def trace_text(trace: Trace) -> str:
    """The JSON lines of ``trace``: header, snapshots and events in order, end."""
    lines: list[str] = []
    snaps = {s.index: s for s in trace.snapshots}
    for record in _records(trace, snaps):
        lines.append(json.dumps(record, ensure_ascii=False, separators=(", ", ": ")))
    return "\n".join(lines) + "\n"


def _records(
    trace: Trace, snaps: Mapping[int, Snapshot]
) -> Iterator[HeaderRecord | EventRecord | SnapshotRecord | EndRecord]:
    yield header_json(trace.header)
    for e in trace.events:
        if e.index in snaps:
            yield snapshot_json(snaps[e.index])
        yield event_json(e)
    tail = [s for s in trace.snapshots if s.index >= len(trace.events)]
    for s in tail:
        yield snapshot_json(s)
    yield end_json(trace.end)


def with_timing(trace: Trace, timing: bool) -> Trace:
    """``trace`` itself, or without its seconds (for golden files)."""
    if timing:
        return trace
    return replace(trace, events=tuple(replace(e, seconds=None) for e in trace.events))
