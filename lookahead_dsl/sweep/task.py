"""One run of a sweep, as a worker does it: the model and the job in, a row out.

The function is pure but for the timing columns: the model comes parsed
(not a path), the choice policy is seeded, and the robot models are built
from the model alone (cached per worker process by the model's digest, since
the runs of one source share them).
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict

from ..automata import BudgetExceeded
from ..diagnostics import DiagnosticError
from ..online import OnlineSupervisor, Run, run_supervisor
from ..online.metrics import makespan_lower_bound, schedule
from ..semantics.model import Model
from ..warehouse.robots import RobotModel, robot_models
from .plan import COLUMNS, KEY, Job

__all__ = ["execute"]

_MODELS: OrderedDict[str, list[RobotModel]] = OrderedDict()
_CACHED = 4  # sources whose robot models a worker keeps


def execute(model: Model, digest: str, job: Job) -> dict[str, str]:
    """The results.csv row of ``job`` on ``model`` (``digest`` names the model)."""
    row = dict(zip(KEY, job.key))
    try:
        rms = _robot_models(model, digest)
    except DiagnosticError:
        return _failed(row, "error")
    bound = makespan_lower_bound(rms, job.outside)
    sup = OnlineSupervisor(model, rms, **dict(job.settings))
    t0 = time.perf_counter()
    try:
        run = run_supervisor(sup)
    except BudgetExceeded:
        return _failed(row, "budget", bound)
    seconds = time.perf_counter() - t0
    row.update(_measures(run, job.outside, bound))
    row["seconds"] = f"{seconds:.4f}"
    return row


def _robot_models(model: Model, digest: str) -> list[RobotModel]:
    if digest in _MODELS:
        _MODELS.move_to_end(digest)
        return _MODELS[digest]
    rms = robot_models(model)
    _MODELS[digest] = rms
    while len(_MODELS) > _CACHED:
        _MODELS.popitem(last=False)
    return rms


def _measures(run: Run, outside: tuple[int, ...], bound: int) -> dict[str, str]:
    delivered = run.outcome == "delivered"
    timing = schedule(run, outside)
    ms = sorted(s.seconds * 1000 for s in run.steps)
    return {
        "outcome": run.outcome,
        "events": str(run.events_fired),
        "makespan": str(timing.makespan) if delivered else "",
        "makespan_lower_bound": str(bound),
        "sum_of_costs": str(timing.sum_of_costs) if delivered else "",
        "max_sup_states": str(run.max_supervisor_states),
        "rescue_moves": str(sum(1 for s in run.steps if s.note and "rescue:" in s.note)),
        "decision_ms_p50": _ms(_rank(ms, 0.50)),
        "decision_ms_p99": _ms(_rank(ms, 0.99)),
        "decision_ms_max": _ms(ms[-1] if ms else None),
    }


def _rank(values: list[float], q: float) -> float | None:
    """The nearest-rank ``q`` quantile of sorted ``values``."""
    if not values:
        return None
    return values[max(0, math.ceil(q * len(values)) - 1)]


def _ms(value: float | None) -> str:
    return "" if value is None else f"{value:.4f}"


def _failed(row: dict[str, str], outcome: str, bound: int | None = None) -> dict[str, str]:
    """A run that never finished: over the budget, or robot models that cannot be built."""
    row = dict.fromkeys(COLUMNS, "") | row
    row["outcome"] = outcome
    if bound is not None:
        row["makespan_lower_bound"] = str(bound)
    return row
