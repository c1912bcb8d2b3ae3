"""A closed-loop run of the online supervisor: decide, choose, fire, repeat.

:func:`run_supervisor` drives an :class:`OnlineSupervisor` from a start
state until every robot is delivered (outcome ``delivered``), gamma(q) is
empty (``blocked``) or ``steps`` events have fired (``stopped``), applying
the model's changes (robots arriving or failing, cells blocked) at their
event counts.  The :class:`Run` it returns turns into the JSON of docs/online.md
with :meth:`Run.to_json`, and into the typed event trace of
:mod:`.trace` with :meth:`Run.to_trace`.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from statistics import median
from typing import Any, Callable, Mapping, Sequence

from ..semantics.model import Model
from .changes import ChangeApplier
from .policy import ChoicePolicy, moves_to_marker
from .robot import Placement, RobotModels
from .supervisor import Decision, OnlineSupervisor
from .trace import SNAPSHOT_EVERY, Header, RunRecord, Scalar, StepRecord, Trace, TraceBuilder


@dataclass(frozen=True)
class Step:
    """One decision of a run and the event it fired (None on the last, blocked step)."""

    state: tuple[int, ...]  # cells in robot order
    robots: tuple[int, ...]
    window_states: tuple[int, ...]
    supervisor_states: int
    group_supervisor_states: tuple[int, ...]
    enabled: tuple[int, ...]
    fired: int | None
    seconds: float
    note: str | None = None
    changes: tuple[str, ...] = ()
    robot: int | None = None  # the robot ``fired`` belongs to (not in the JSON)

    def to_json(self, timing: bool = True) -> StepRecord:
        out: StepRecord = {
            "state": list(self.state),
            "robots": list(self.robots),
            "window_states": list(self.window_states),
            "supervisor_states": self.supervisor_states,
            "group_supervisor_states": list(self.group_supervisor_states),
            "enabled": list(self.enabled),
            "fired": self.fired,
        }
        if self.note:
            out["note"] = self.note
        if self.changes:
            out["changes"] = list(self.changes)
        if timing:
            out["seconds"] = round(self.seconds, 6)
        return out


@dataclass
class Run:
    """The record of a run; ``model`` is the spec that was run."""

    outcome: str  # "delivered", "blocked" or "stopped"
    steps: list[Step]
    final_state: tuple[int, ...]
    robots: tuple[int, ...]
    reason: str | None = None
    robots_involved: tuple[int, ...] = ()
    settings: dict[str, Scalar] = field(default_factory=dict)
    model: Model | None = field(default=None, compare=False)

    def __repr__(self) -> str:
        robots = " ".join(map(str, self.robots))
        return (
            f"Run({self.outcome} after {self.events_fired} events, robots {robots}, "
            f"largest SUP(q) {self.max_supervisor_states})"
        )

    @property
    def events_fired(self) -> int:
        return sum(1 for s in self.steps if s.fired is not None)

    @property
    def max_supervisor_states(self) -> int:
        return max((s.supervisor_states for s in self.steps), default=0)

    @property
    def fired(self) -> list[int]:
        return [s.fired for s in self.steps if s.fired is not None]

    def step_seconds(self) -> tuple[float, float]:
        """(median, max) seconds per decision."""
        ts = [s.seconds for s in self.steps]
        return (median(ts), max(ts)) if ts else (0.0, 0.0)

    def to_json(self, timing: bool = True) -> RunRecord:
        out: RunRecord = {
            "outcome": self.outcome,
            "robots": list(self.robots),
            "settings": self.settings,
            "steps": [s.to_json(timing) for s in self.steps],
            "final_state": list(self.final_state),
            "max_supervisor_states": self.max_supervisor_states,
            "events_fired": self.events_fired,
        }
        if self.reason:
            out["reason"] = self.reason
            out["robots_involved"] = list(self.robots_involved)
        if timing:
            med, mx = self.step_seconds()
            out["seconds"] = {
                "median": round(med, 6),
                "max": round(mx, 6),
                "total": round(sum(s.seconds for s in self.steps), 6),
            }
        return out

    def to_trace(self, spec_hash: str = "", snapshot_every: int = SNAPSHOT_EVERY, timing: bool = True) -> Trace:
        """The run as a typed :class:`~.trace.Trace`: one event per step, a
        snapshot every ``snapshot_every`` steps and wherever the cells jump
        (a change of the spec, a robot arriving)."""
        first = self.steps[0] if self.steps else None
        robots, start = (first.robots, first.state) if first else (self.robots, self.final_state)
        header = Header(robots, start, tuple(self.settings.items()), spec_hash, snapshot_every)
        build = TraceBuilder(header)
        after = [(s.robots, s.state) for s in self.steps[1:]] + [(self.robots, self.final_state)]
        for step, (next_robots, next_state) in zip(self.steps, after):
            if step.robots != build.robots or step.state != build.cells:
                build.reset(step.robots, step.state)
            mover = step.robot if step.robot is not None else _mover(step, next_robots, next_state)
            target = next_state[next_robots.index(mover)] if mover in next_robots else None
            build.event(
                step.fired,
                mover if step.fired is not None else None,
                target if step.fired is not None else None,
                seconds=step.seconds if timing else None,
                sizes=step.group_supervisor_states,
                supervisor_states=step.supervisor_states,
                window_states=step.window_states,
                enabled=step.enabled,
                note=step.note,
                changes=step.changes,
            )
        return build.end(self.outcome, self.reason, self.robots_involved, self.robots, self.final_state)


def _mover(step: Step, robots: tuple[int, ...], state: tuple[int, ...]) -> int | None:
    """The one robot whose cell differs between ``step`` and the state after it, if one."""
    if robots != step.robots:
        return None
    moved = [r for r, a, b in zip(robots, step.state, state) if a != b]
    return moved[0] if len(moved) == 1 else None


def run_json_text(data: Mapping[str, Any]) -> str:
    """A run's JSON with one step per line (readable, diffable golden traces)."""
    parts = []
    for key, value in data.items():
        if key == "steps":
            steps = ",\n".join("    " + json.dumps(s) for s in value)
            parts.append(f'  "steps": [\n{steps}\n  ]' if value else '  "steps": []')
        else:
            parts.append(f"  {json.dumps(key)}: {json.dumps(value)}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


def run_supervisor(
    sup: OnlineSupervisor,
    start: tuple[int, ...] | None = None,
    steps: int | None = None,
    on_step: Callable[[Step], None] | None = None,
    changes: ChangeApplier | None = None,
) -> Run:
    """Run ``sup`` from ``start`` (default: every robot waiting) to an outcome.

    ``changes`` defaults to the model's own (``sup.model.changes``).
    """
    s = sup.settings
    policy = ChoicePolicy(s.choice, s.seed)
    state = tuple(start) if start is not None else sup.initial_state()
    changes = changes if changes is not None else ChangeApplier(sup, sup.model.changes)
    record: list[Step] = []
    remaining = _remaining(sup)
    while True:
        state, applied = changes.apply(len([r for r in record if r.fired is not None]), state)
        if applied:
            remaining = _remaining(sup)
        if sup.delivered(state) and not changes.pending:
            return _end(sup, "delivered", record, state)
        if steps is not None and len(record) >= steps:
            return _end(sup, "stopped", record, state)
        t0 = time.perf_counter()
        d = sup.decide(state)
        dt = time.perf_counter() - t0
        fired = None
        if d.enabled:
            fired = policy.choose(d.enabled, lambda lab: remaining(state, lab))
        step = _step(d, fired, dt, applied, sup.robot_of(fired) if fired is not None else None)
        record.append(step)
        if on_step:
            on_step(step)
        if fired is None:
            if d.delivered:  # waiting for a change that arrives later
                state = changes.skip_to_next(state)
                continue
            return _end(sup, "blocked", record, state, d)
        state = sup.step(state, fired)


def run_model(
    model: Model,
    at: Sequence[Placement] | None = None,
    steps: int | None = None,
    seed: int | None = None,
    robot_models: RobotModels | None = None,
    on_step: Callable[[Step], None] | None = None,
    **overrides: Any,
) -> Run:
    """Run the online supervisor on ``model`` (its changes included).

    ``at``: one entry per robot (a cell, ``"cell:n"`` or ``(cell, n)``) to
    start from instead of everyone waiting; ``steps``: stop after that many
    events; ``seed`` and ``overrides``: :class:`~.settings.Settings` fields.
    """
    sup = OnlineSupervisor(model, robot_models, seed=seed, **overrides)
    start = sup.state_at(at) if at is not None else None
    return run_supervisor(sup, start, steps, on_step)


def _remaining(sup: OnlineSupervisor) -> Callable[[tuple[int, ...], int], int]:
    dist = {
        r: moves_to_marker(sup.robot_model(r).automaton.delta, sup.robot_model(r).automaton.marked)
        for r in sup.robot_ids
    }
    ids = sup.robot_ids

    def remaining(state: tuple[int, ...], label: int) -> int:
        r = sup.robot_of(label)
        return dist[r][state[ids.index(r)]] if r is not None else 0

    return remaining


def _step(d: Decision, fired: int | None, dt: float, applied: tuple[str, ...], robot: int | None) -> Step:
    return Step(
        d.cells,
        d.robot_ids,
        d.window_states,
        d.supervisor_states,
        d.group_supervisor_states,
        d.enabled,
        fired,
        dt,
        d.note,
        applied,
        robot,
    )


def _end(
    sup: OnlineSupervisor, outcome: str, record: list[Step], state: Sequence[int], d: Decision | None = None
) -> Run:
    return Run(
        outcome,
        record,
        sup.cells(state),
        sup.robot_ids,
        d.reason if d else None,
        d.robots_involved if d else (),
        sup.settings.summary(),
        sup.model,
    )


def closed_loop(sup: OnlineSupervisor) -> tuple[set[tuple[int, ...]], list[tuple[int, ...]]]:
    """The whole closed loop from the initial state, trying every event of
    gamma(q) at every state: (reachable states, states where gamma(q) is empty
    before every robot is delivered), the halts in discovery order."""
    start = sup.initial_state()
    seen = {start}
    todo = [start]
    halts = []
    while todo:
        q = todo.pop()
        d = sup.decide(q)
        if d.delivered:
            continue
        if not d.enabled:
            halts.append(q)
        for e in d.enabled:
            t = sup.step(q, e)
            if t not in seen:
                seen.add(t)
                todo.append(t)
    return seen, halts
