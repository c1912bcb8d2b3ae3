"""The one trace reader: a file of either form to a typed :class:`~lookahead_dsl.online.trace.Trace`,
as untrusted input.

Both forms are read like every file (a regular file of at most 16 MiB, E901)
and must be UTF-8 (E911).  A file whose first line is an event-trace header
(``{"trace": "lookahead-events", ...}``, :mod:`lookahead_dsl.online.trace`) is read line by line:
each line one JSON object (E911, E912 when nested too deep), each field of
the type and range the writer gives it (E913), and the records in an order
the writer makes: the header first, events numbered from 0, each snapshot
before the event it names, a robot's move from the cell it is in, one end
record last whose count of events is right (E913).  Any other file is the
run JSON of ``lookahead run --json`` (:mod:`.trace_json`).  Against a spec, a
robot it does not know or a cell outside its warehouse is E914.  Every
diagnostic points at the line and column of the bad value.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, NoReturn, cast

from ..diagnostics import MAX_FILE_BYTES, Diagnostic, DiagnosticError, FileRefused, Span, read_limited
from ..online.run import Run, Step
from ..online.trace import (
    End,
    EndRecord,
    Event,
    EventRecord,
    Header,
    HeaderRecord,
    RunRecord,
    Snapshot,
    SnapshotRecord,
    Trace,
    end_of,
    event_of,
    header_of,
    snapshot_of,
)
from ..semantics.model import Model
from .trace_json import (
    HINT,
    SpecFit,
    Where,
    check_fits,
    fields_problem,
    json_offset,
    parse_run_json,
    record_shape,
    span_at,
    too_deep,
)

MAX_RECORDS = 2_000_000  # lines of an event trace
EVENT_HINT = "give the event trace that `lookahead run --events FILE` wrote for this spec"

HEADER = record_shape(
    HeaderRecord,
    {
        "trace": "format",
        "version": "version",
        "spec": "text",
        "robots": "robots",
        "start": "counts",
        "snapshot_every": "robot",
        "settings": "scalars",
    },
)
EVENT = record_shape(
    EventRecord,
    {
        "event": "count",
        "label": "count",
        "robot": "robot",
        "from": "count",
        "to": "count",
        "tick": "count",
        "seconds": "seconds",
        "sizes": "counts",
        "supervisor_states": "count",
        "window_states": "counts",
        "enabled": "counts",
        "note": "text",
        "changes": "texts",
    },
)
SNAPSHOT = record_shape(SnapshotRecord, {"snapshot": "count", "robots": "robots", "cells": "counts"})
END = record_shape(
    EndRecord,
    {
        "end": "outcome",
        "events": "count",
        "robots": "robots",
        "cells": "counts",
        "reason": "text",
        "robots_involved": "robots",
    },
)


def read_trace(path: str, model: Model | None = None) -> Trace:
    """The checked trace in file ``path`` (either form; one that fits
    ``model``, if given); :class:`DiagnosticError` (E901, E911-E914) at the
    first problem."""
    try:
        data = read_limited(path, MAX_FILE_BYTES)
    except FileRefused as exc:
        raise DiagnosticError(Diagnostic("E901", f"cannot read `{path}`: it {exc}", None, HINT)) from None
    except OSError as exc:
        raise DiagnosticError(Diagnostic("E901", f"cannot read `{path}`: {exc.strerror or exc}", None, HINT)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[: exc.start].decode("utf-8", errors="replace")
        raise DiagnosticError(
            Diagnostic(
                "E911",
                f"the trace is not UTF-8 text (byte 0x{data[exc.start]:02x})",
                span_at(before, path, len(before)),
                HINT,
            )
        ) from None
    return parse_trace(text, path, model)


def parse_trace(text: str, name: str = "<trace>", model: Model | None = None) -> Trace:
    """The checked trace in ``text`` (the text of file ``name``), either form."""
    if is_event_trace(text):
        return _EventReader(text, name, model).read()
    data = parse_run_json(text, name)
    if model is not None:
        check_fits(model, data, text, name)
    return trace_of_run_json(data)


def is_event_trace(text: str) -> bool:
    """Whether ``text`` starts like an event trace (its header's first key)."""
    return text.lstrip()[:40].replace(" ", "").startswith('{"trace":')


def trace_of_run_json(data: RunRecord) -> Trace:
    """The typed trace of a checked run JSON (:func:`.trace_json.parse_run_json`)."""
    steps = [
        Step(
            state=tuple(s["state"]),
            robots=tuple(s["robots"]),
            window_states=tuple(s["window_states"]),
            supervisor_states=s["supervisor_states"],
            group_supervisor_states=tuple(s.get("group_supervisor_states", ())),
            enabled=tuple(s["enabled"]),
            fired=s["fired"],
            seconds=s.get("seconds", 0.0),
            note=s.get("note"),
            changes=tuple(s.get("changes", ())),
        )
        for s in data["steps"]
    ]
    run = Run(
        outcome=data["outcome"],
        steps=steps,
        final_state=tuple(data["final_state"]),
        robots=tuple(data["robots"]),
        reason=data.get("reason"),
        robots_involved=tuple(data.get("robots_involved", ())),
        settings=dict(data.get("settings", {})),
    )
    return run.to_trace(timing=all("seconds" in s for s in data["steps"]) and bool(steps))


@dataclass
class _Place:
    """The robots and cells the reader has followed so far."""

    robots: tuple[int, ...] = ()
    cells: list[int] = field(default_factory=list)
    where: dict[int, int] = field(default_factory=dict)

    def reset(self, robots: tuple[int, ...], cells: tuple[int, ...]) -> None:
        self.robots, self.cells = robots, list(cells)
        self.where = {r: k for k, r in enumerate(robots)}


class _EventReader:
    """Reads the lines of an event trace into a :class:`Trace`, checking as it goes."""

    def __init__(self, text: str, name: str, model: Model | None):
        self.lines = text.split("\n")
        if self.lines and self.lines[-1] == "":
            self.lines.pop()
        self.name = name
        self.fits = SpecFit(model) if model is not None else None
        self.place = _Place()
        self.events: list[Event] = []
        self.snapshots: list[Snapshot] = []
        self.fired = 0

    def read(self) -> Trace:
        if len(self.lines) > MAX_RECORDS:
            self._fail(MAX_RECORDS, (), f"an event trace has at most {MAX_RECORDS:,} lines", "E913")
        header = self._header(cast(HeaderRecord, self._checked(0, self._json(0), HEADER, "the header")))
        end = None
        for k in range(1, len(self.lines)):
            if end is not None:
                self._fail(k, (), f"line {k + 1} follows the end record", "E913")
            end = self._line(k)
        if end is None:
            self._fail(len(self.lines) - 1, (), "the trace has no end record (the run did not finish writing?)", "E913")
        return Trace(header, tuple(self.events), tuple(self.snapshots), end)

    def _line(self, k: int) -> End | None:
        rec = self._json(k)
        if "event" in rec:
            self._event(k, cast(EventRecord, self._checked(k, rec, EVENT, "event")))
        elif "snapshot" in rec:
            self._snapshot(k, cast(SnapshotRecord, self._checked(k, rec, SNAPSHOT, "snapshot")))
        elif "end" in rec:
            return self._end(k, cast(EndRecord, self._checked(k, rec, END, "the end record")))
        else:
            self._fail(k, (), f"line {k + 1} is not an `event`, `snapshot` or `end` record", "E913")
        return None

    # -- records --------------------------------------------------------------------

    def _header(self, rec: HeaderRecord) -> Header:
        header = header_of(rec)
        self._same_length(0, header.robots, header.start, "start", "the header")
        self._fit(0, header.robots, header.start, "start")
        self.place.reset(header.robots, header.start)
        return header

    def _event(self, k: int, rec: EventRecord) -> None:
        event = event_of(rec)
        index, robot, source, target = event.index, event.robot, event.source, event.target
        if index != len(self.events):
            self._fail(k, ("event",), f"event {index} where event {len(self.events)} comes next", "E913")
        if robot is not None:
            if event.label is None or source is None or target is None:
                self._fail(
                    k, ("robot",), f"event {index} moves robot {robot} but lacks `label`, `from` or `to`", "E913"
                )
            if robot not in self.place.where:
                self._fail(k, ("robot",), f"event {index} moves robot {robot}, which is not in the run", "E913")
            here = self.place.cells[self.place.where[robot]]
            if source != here:
                self._fail(
                    k,
                    ("from",),
                    f"event {index} moves robot {robot} from cell {source}, but it is at cell {here}",
                    "E913",
                )
            self._fit(k, (robot,), (target,), "to", single=True)
            self.place.cells[self.place.where[robot]] = target
        self.fired += event.label is not None
        self.events.append(event)

    def _snapshot(self, k: int, rec: SnapshotRecord) -> None:
        snap = snapshot_of(rec)
        if snap.index != len(self.events):
            self._fail(
                k,
                ("snapshot",),
                f"a snapshot before event {snap.index} where event {len(self.events)} comes next",
                "E913",
            )
        self._same_length(k, snap.robots, snap.cells, "cells", "the snapshot")
        self._fit(k, snap.robots, snap.cells, "cells")
        self.place.reset(snap.robots, snap.cells)
        self.snapshots.append(snap)

    def _end(self, k: int, rec: EndRecord) -> End:
        end = end_of(rec)
        self._same_length(k, end.robots, end.cells, "cells", "the end record")
        self._fit(k, end.robots, end.cells, "cells")
        if end.events != self.fired:
            self._fail(
                k, ("events",), f"the end record counts {end.events} events, the trace fired {self.fired}", "E913"
            )
        return end

    # -- checks -----------------------------------------------------------------------

    def _json(self, k: int) -> dict[str, Any]:
        line = self.lines[k]
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            self._fail_at(k, exc.pos, f"line {k + 1} is not JSON: {exc.msg}", "E911")
        except RecursionError:
            self._fail_at(k, too_deep(line), f"line {k + 1} nests lists or objects too deep to read", "E912")
        if not isinstance(rec, dict):
            self._fail(k, (), f"line {k + 1} is not a JSON object", "E913")
        return rec

    def _checked(self, k: int, rec: dict[str, Any], shape: dict[str, tuple[bool, str]], what: str) -> dict[str, Any]:
        if what == "event":
            what = f"event {rec['event']}" if type(rec.get("event")) is int else "an event"
        found = fields_problem(rec, shape, (), what)
        if found is not None:
            self._fail(k, found[0], found[1], "E913")
        return rec

    def _same_length(self, k: int, robots: tuple[int, ...], cells: tuple[int, ...], key: str, what: str) -> None:
        if len(robots) != len(cells):
            self._fail(k, (key,), f"{what} has {len(robots)} robots but {len(cells)} cells", "E913")

    def _fit(self, k: int, robots: tuple[int, ...], cells: tuple[int, ...], key: str, single: bool = False) -> None:
        if self.fits is None:
            return
        found = self.fits.problem(robots, cells)
        if found is not None:
            bad_robot, at, message = found
            where: Where = (key,) if single else (("robots", at) if bad_robot else (key, at))
            self._fail(k, where, f"a trace of another spec: {message}", "E914")

    def _fail(self, k: int, where: Where, message: str, code: str) -> NoReturn:
        line = self.lines[k] if k < len(self.lines) else ""
        self._fail_at(k, json_offset(line, where) if where else 0, message, code)

    def _fail_at(self, k: int, col: int, message: str, code: str) -> NoReturn:
        line_no = k + 1
        span = Span(self.name, line_no, col + 1, line_no, col + 2)
        raise DiagnosticError(Diagnostic(code, message, span, EVENT_HINT))
