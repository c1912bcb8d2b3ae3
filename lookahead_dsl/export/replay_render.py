"""A replay as bytes: a run or a trace of any form (:mod:`.trace_read`)
drawn as the animated SVG of :mod:`.replay`, its HTML page
(:mod:`.replay_page`), or on a grid too large for numbered cells the canvas
page of :mod:`.replay_fleet`."""

from __future__ import annotations

from typing import Any, Sequence, cast

from ..online import Run
from ..online.trace import RunRecord, Trace
from ..semantics.model import Model
from ..warehouse.robots import RobotModel
from .replay import replay_svg
from .replay_fleet import fleet_replay_html, is_fleet_size
from .replay_frames import with_arrivals
from .replay_page import replay_html
from .trace_json import fit_problem, trace_problem
from .trace_read import parse_trace, trace_of_run_json


def render_replay(
    model: Model, robots: Sequence[RobotModel], trace: Run | Trace | str | RunRecord | dict[str, Any], fmt: str
) -> bytes:
    """The replay as bytes: ``fmt`` is "svg" or "html" (only "html", the
    canvas page of :mod:`.replay_fleet`, on a grid too large for numbered
    cells; ``robots`` is not needed there).

    ``trace`` is a :class:`~lookahead_dsl.online.Run` (what ``la.run``
    returns), a typed :class:`Trace`, the run's JSON (``Run.to_json()``) or
    either file form as text.  Text is checked like a file
    (:class:`DiagnosticError`, E911-E914, positioned in ``<trace>``); in the
    JSON's data, a field of the wrong type or a robot or cell of another spec
    is a ``ValueError``.
    """
    if isinstance(trace, Run):
        trace = trace.to_trace(timing=False)
    if isinstance(trace, str):
        data = parse_trace(trace, "<trace>", model)
    elif isinstance(trace, dict):
        found = trace_problem(trace) or fit_problem(model, cast(RunRecord, trace))
        if found is not None:
            raise ValueError(found[1])
        data = trace_of_run_json(cast(RunRecord, trace))
    else:
        data = trace
    if model.warehouse is not None and is_fleet_size(model.warehouse):
        if fmt != "html":
            raise ValueError(
                f"a grid of {model.warehouse.rows} x {model.warehouse.cols} cells is replayed as "
                f".html (a canvas page), not .{fmt}"
            )
        return fleet_replay_html(model, data).encode("utf-8")
    robots = with_arrivals(model, robots)
    if fmt == "svg":
        return replay_svg(model, robots, data).encode("utf-8")
    if fmt == "html":
        return replay_html(model, robots, data).encode("utf-8")
    raise ValueError(f"a replay is drawn as .svg or .html, not .{fmt}")
