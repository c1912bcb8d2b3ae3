"""Checking the run JSON of ``lookahead run --trace`` (or ``--json``) as untrusted input.

:mod:`.trace_read` reads a trace file like every file (a regular file of at
most 16 MiB); in the run JSON form its JSON is decoded (E911; nesting deeper than Python's stack allows is E912)
and every field the replay uses is checked for its type and range before
anything is drawn (E913), so that no string of the file reaches the picture
where a number is expected.  A trace of another spec (a robot the spec does
not know, a cell outside its warehouse) is E914.  Each diagnostic points at
the line and column of the bad value in the file.

The checks walk the trace's known shape only (an object of steps of lists of
numbers), so however the file nests, nothing here recurses into it.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any, NotRequired, Sequence, cast, get_origin, get_type_hints

from ..diagnostics import Diagnostic, DiagnosticError, Span
from ..online.trace import FORMAT, OUTCOMES, VERSION, RunRecord, StepRecord
from ..semantics.model import Model

MAX_NUMBER = 999_999_999  # cells, robots, events and counts: at most 9 digits
MAX_STEPS = 100_000
HINT = "give the trace that `lookahead run --trace FILE` wrote for this spec"

Where = tuple[Any, ...]  # keys and indexes from the top of the trace to a value


def parse_run_json(text: str, name: str = "<trace>") -> RunRecord:
    """The checked run JSON in ``text`` (the text of file ``name``)."""
    try:
        trace = json.loads(text)
    except json.JSONDecodeError as exc:
        where = Span(name, exc.lineno, exc.colno, exc.lineno, exc.colno + 1)
        raise DiagnosticError(Diagnostic("E911", f"the trace is not JSON: {exc.msg}", where, HINT)) from None
    except RecursionError:
        offset = too_deep(text)
        raise DiagnosticError(
            Diagnostic("E912", "the trace nests lists or objects too deep to read", span_at(text, name, offset), HINT)
        ) from None
    found = trace_problem(trace)
    if found is not None:
        raise DiagnosticError(Diagnostic("E913", found[1], span_at(text, name, json_offset(text, found[0])), HINT))
    return cast(RunRecord, trace)


class SpecFit:
    """The robots and cells of a spec, to check a trace against."""

    def __init__(self, model: Model):
        w = model.warehouse
        self.ids = {r.id for r in model.robots}
        self.ids |= {c.robot.id for c in model.changes if c.kind == "arrive" and c.robot is not None}
        self.size = w.rows * w.cols if w is not None else None
        self.outside = {w.waiting, w.delivery_cell} if w is not None else set()

    def problem(self, robots: Sequence[int], cells: Sequence[int]) -> tuple[bool, int, str] | None:
        """(whether the robot is wrong, else its cell; index; what is wrong)
        of the first robot or cell not of the spec, or None."""
        if self.size is None:
            return None
        for k, (rid, cell) in enumerate(zip(robots, cells)):
            if rid not in self.ids:
                return True, k, f"robot {rid} is not in the spec"
            if not (1 <= cell <= self.size or cell in self.outside):
                return False, k, f"cell {cell} of robot {rid} is not in the warehouse"
        return None


def fit_problem(model: Model, trace: RunRecord) -> tuple[Where, str] | None:
    """Where a checked trace does not fit ``model`` (a robot it does not know,
    a cell outside its warehouse), or None."""
    fit = SpecFit(model)
    places: list[tuple[Where, list[int], list[int]]] = [
        (("steps", i), step["robots"], step["state"]) for i, step in enumerate(trace["steps"])
    ]
    places.append(((), trace["robots"], trace["final_state"]))
    for at, robots, cells in places:
        found = fit.problem(robots, cells)
        if found is not None:
            key = "robots" if found[0] else ("state" if at else "final_state")
            return at + (key, found[1]), found[2]
    return None


def check_fits(model: Model, trace: RunRecord, text: str | None = None, name: str = "<trace>") -> None:
    """E914 at the value when ``trace`` (read from ``text``) does not fit ``model``."""
    found = fit_problem(model, trace)
    if found is not None:
        where = span_at(text, name, json_offset(text, found[0])) if text is not None else None
        raise DiagnosticError(Diagnostic("E914", f"a trace of another spec: {found[1]}", where, HINT))


# --- the shape of a trace ---------------------------------------------------------


# field: (required, kind); kinds: "count" a whole number 0..MAX_NUMBER, "robot"
# 1..MAX_NUMBER, "counts"/"robots" lists of those, "event?" a count or null,
# "text", "texts", "number" (seconds), "scalars" an object of plain values.
def record_shape(record: Any, kinds: dict[str, str]) -> dict[str, tuple[bool, str]]:
    """field: (required, kind) of the typed record ``record`` (a TypedDict of
    :mod:`lookahead_dsl.online.trace`), checked in the order of ``kinds``,
    which must name each of its fields.  Whether a field is required is read
    from its ``NotRequired`` (the class's own key sets miss it when the
    annotations are strings)."""
    hints = get_type_hints(record, include_extras=True)
    if set(kinds) != set(hints):
        raise TypeError(f"the kinds of {record.__name__} name {sorted(kinds)}, not {sorted(hints)}")
    return {key: (get_origin(hints[key]) is not NotRequired, kind) for key, kind in kinds.items()}


TOP = record_shape(
    RunRecord,
    {
        "outcome": "outcome",
        "robots": "robots",
        "steps": "steps",
        "final_state": "counts",
        "max_supervisor_states": "count",
        "events_fired": "count",
        "settings": "scalars",
        "reason": "text",
        "robots_involved": "robots",
        "seconds": "scalars",
    },
)
STEP = record_shape(
    StepRecord,
    {
        "state": "counts",
        "robots": "robots",
        "window_states": "counts",
        "supervisor_states": "count",
        "enabled": "counts",
        "fired": "event?",
        "group_supervisor_states": "counts",
        "note": "text",
        "changes": "texts",
        "seconds": "number",
    },
)

WHAT = {
    "count": f"a whole number 0..{MAX_NUMBER:,}",
    "robot": f"a robot number 1..{MAX_NUMBER:,}",
    "counts": "a list of whole numbers",
    "robots": "a list of robot numbers",
    "event?": "an event number or null",
    "text": "a string",
    "texts": "a list of strings",
    "number": "a number",
    "scalars": "an object of numbers, strings, booleans or nulls",
    "outcome": " or ".join(f'"{o}"' for o in OUTCOMES),
    "steps": f"a list of at most {MAX_STEPS:,} steps",
    "seconds": "a number of seconds, 0 or more",
    "format": f'"{FORMAT}"',
    "version": f"{VERSION} (the version this reader knows)",
}


def trace_problem(trace: Any) -> tuple[Where, str] | None:
    """The first field of ``trace`` that is not what ``lookahead run`` writes:
    (where, what is wrong), or None for a good trace."""
    if not isinstance(trace, dict):
        return (), "a trace is a JSON object with `outcome`, `robots`, `steps` and `final_state`"
    found = fields_problem(trace, TOP, ())
    if found is not None:
        return found
    for i, step in enumerate(trace["steps"]):
        if not isinstance(step, dict):
            return ("steps", i), f"step {i} is not an object"
        found = fields_problem(step, STEP, ("steps", i))
        if found is None and len(step["state"]) != len(step["robots"]):
            found = ("steps", i, "state"), f"step {i} has {len(step['robots'])} robots but {len(step['state'])} cells"
        if found is not None:
            return found
    if len(trace["final_state"]) != len(trace["robots"]):
        return ("final_state",), (
            f"`final_state` has {len(trace['final_state'])} cells for {len(trace['robots'])} robots"
        )
    return None


def fields_problem(
    data: dict[str, Any], shape: dict[str, tuple[bool, str]], at: Where, where: str | None = None
) -> tuple[Where, str] | None:
    """The first field of ``data`` (at ``at``, called ``where`` in messages)
    that ``shape`` does not allow, or None."""
    if where is None:
        where = f"step {at[1]}" if at else "the trace"
    for key, (required, kind) in shape.items():
        if key not in data:
            if required:
                return at, f"{where} has no `{key}`"
            continue
        bad = _bad(data[key], kind)
        if bad is not None:
            return at + (key,) + bad, f"`{key}` of {where} must be {WHAT[kind]}"
    return None


def _bad(value: Any, kind: str) -> Where | None:
    """None when ``value`` is of ``kind``, else where inside it the fault is (() itself)."""
    if kind in ("count", "robot"):
        return None if _whole(value, 1 if kind == "robot" else 0) else ()
    if kind == "event?":
        return None if value is None or _whole(value, 0) else ()
    if kind in ("counts", "robots"):
        if not isinstance(value, list):
            return ()
        low = 1 if kind == "robots" else 0
        return next(((i,) for i, x in enumerate(value) if not _whole(x, low)), None)
    if kind == "text":
        return None if isinstance(value, str) else ()
    if kind == "texts":
        if not isinstance(value, list):
            return ()
        return next(((i,) for i, x in enumerate(value) if not isinstance(x, str)), None)
    if kind == "number":
        return None if isinstance(value, (int, float)) and not isinstance(value, bool) else ()
    if kind == "scalars":
        if not isinstance(value, dict):
            return ()
        plain = (str, int, float, bool, type(None))
        return next(((k,) for k, x in value.items() if not isinstance(x, plain)), None)
    if kind == "outcome":
        return None if value in OUTCOMES else ()
    if kind == "seconds":
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        return None if number and math.isfinite(value) and value >= 0 else ()
    if kind == "format":
        return None if value == FORMAT else ()
    if kind == "version":
        return None if type(value) is int and value == VERSION else ()
    assert kind == "steps", kind
    return None if isinstance(value, list) and len(value) <= MAX_STEPS else ()


def _whole(value: Any, low: int) -> bool:
    return type(value) is int and low <= value <= MAX_NUMBER


# --- positions in the JSON text ------------------------------------------------------

_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[{}\[\]:,]|[^\s{}\[\]:,"]+')
_BRACKET = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def json_offset(text: str, path: Sequence[Any]) -> int:
    """The offset in ``text`` (valid JSON) where the value at ``path`` starts
    (0 when there is none): one pass over the tokens, with a stack of its own."""
    target = list(path)
    stack: list[list[Any]] = []  # per open container: [is object, key or index, expecting a key]
    for m in _TOKEN.finditer(text):
        tok = m.group()
        top = stack[-1] if stack else None
        if top is not None and top[0] and top[2] and tok not in "},":
            top[1], top[2] = json.loads(tok), False  # a key; its value follows the `:`
            continue
        if tok == ":":
            continue
        if tok == ",":
            assert top is not None
            if top[0]:
                top[2] = True
            else:
                top[1] += 1
            continue
        if tok in "]}":
            stack.pop()
            continue
        if [f[1] for f in stack] == target:
            return m.start()
        if tok in "{[":
            stack.append([tok == "{", None if tok == "{" else 0, tok == "{"])
    return 0


def too_deep(text: str) -> int:
    """The offset of the first bracket nested deeper than json can read."""
    depth = 0
    for m in _BRACKET.finditer(text):
        tok = m.group()
        if tok in "[{":
            depth += 1
            if depth >= 100:  # far deeper than a trace, long before json's limit
                return m.start()
        elif tok in "]}":
            depth -= 1
    return 0


def span_at(text: str | None, name: str, offset: int) -> Span:
    if text is None:
        return Span(name, 1, 1, 1, 2)
    line = text.count("\n", 0, offset) + 1
    col = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return Span(name, line, col, line, col + 1)
