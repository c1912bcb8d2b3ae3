"""The frames of a replay: one per decision of a run's :class:`~lookahead_dsl.online.trace.Trace`,
and the final state, each with the moves the supervisor disabled there.

A trace records cells, not model states, so each robot's possible model
states are followed along the fired events (an observer over its automaton,
narrowed by the cell of every step); when a change during the run makes the
trace leave the model, the robot's states at its cell are taken instead.  A
move is *disabled* at a step when one of those states offers it and it is
not among the enabled events.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

from ..diagnostics import DiagnosticError
from ..online.trace import Event, Trace
from ..semantics.model import Model, fleet
from ..warehouse.robots import RobotModel, robot_model

# The SVG's one-line caption names at most this many robots and events.
CAPTION_ROBOTS = 6
CAPTION_EVENTS = 10


@dataclass(frozen=True)
class Frame:
    """One picture of the replay."""

    robots: tuple[int, ...]
    state: tuple[int, ...]
    supervisor_states: int | None = None
    window_states: tuple[int, ...] = ()
    enabled: tuple[int, ...] = ()
    fired: int | None = None
    fired_robot: int | None = None
    fired_direction: str = ""
    # (robot, label, from cell, to cell), sorted
    disabled: tuple[tuple[int, int, int, int], ...] = field(default=())

    def cell_of(self, rid: int) -> int | None:
        """The cell of robot ``rid`` in this frame, or None when it is not in the run."""
        return self.state[self.robots.index(rid)] if rid in self.robots else None

    def caption(self, i: int) -> str:
        """One line: step, cells, SUP(q), enabled, fired."""
        cells = " ".join(f"R{r}@{c}" for r, c in zip(self.robots[:CAPTION_ROBOTS], self.state))
        cells += " …" if len(self.robots) > CAPTION_ROBOTS else ""
        if self.supervisor_states is None:
            return f"final state {i}: {cells}"
        fired = (
            "none (halt)" if self.fired is None else f"{self.fired} (robot {self.fired_robot} {self.fired_direction})"
        )
        enabled = ",".join(map(str, self.enabled[:CAPTION_EVENTS])) or "∅"
        enabled += ",…" if len(self.enabled) > CAPTION_EVENTS else ""
        return f"step {i}: {cells} · SUP(q) {self.supervisor_states} · γ {{{enabled}}} · fired {fired}"

    def as_json(self) -> dict[str, Any]:
        """The frame for the HTML page's script."""
        return {
            "robots": list(self.robots),
            "state": list(self.state),
            "supervisor_states": self.supervisor_states,
            "window_states": list(self.window_states),
            "enabled": list(self.enabled),
            "fired": self.fired,
            "fired_robot": self.fired_robot,
            "fired_direction": self.fired_direction,
            "disabled": [list(d) for d in self.disabled],
        }


def with_arrivals(model: Model, robots: Sequence[RobotModel]) -> list[RobotModel]:
    """``robots`` and a model for every robot that only arrives during the run
    (a change of the spec; with all its tasks, see
    :func:`~lookahead_dsl.semantics.model.fleet`), so the replay can colour it
    and show its disabled moves; a robot whose model cannot be built is left out."""
    out = list(robots)
    known = {rm.robot for rm in out}
    for robot in fleet(model):
        if robot.id in known:
            continue
        try:
            out.append(robot_model(model, robot))
        except DiagnosticError:
            continue
    return sorted(out, key=lambda rm: rm.robot)


class _Observer:
    """The model states robot models may be in, followed along a trace."""

    def __init__(self, robots: Sequence[RobotModel]):
        self.models = {rm.robot: rm for rm in robots}
        self.owner = {lab: rm.robot for rm in robots for lab in rm.automaton.events}
        self.states: dict[int, set[int]] = {}

    def at(self, rid: int, cell: int) -> set[int]:
        """Narrow robot ``rid``'s states to those at ``cell`` (all of them there if none is left)."""
        rm = self.models.get(rid)
        if rm is None:
            return set()
        here = {s for s in self.states.get(rid, ()) if rm.cells[s] == cell}
        if not here:
            here = {s for s, c in enumerate(rm.cells) if c == cell}
        self.states[rid] = here
        return here

    def fire(self, label: int | None) -> None:
        rid = self.owner.get(label) if label is not None else None
        if rid is None:
            return
        delta = self.models[rid].automaton.delta
        self.states[rid] = {delta[s][label] for s in self.states.get(rid, ()) if label in delta[s]}

    def offered(self, rid: int, states: set[int]) -> set[tuple[int, int]]:
        """(label, target cell) of every move out of ``states`` to another cell."""
        rm = self.models[rid]
        out = set()
        for s in states:
            for lab, t in rm.automaton.delta[s].items():
                if rm.cells[t] != rm.cells[s]:
                    out.add((lab, rm.cells[t]))
        return out


def _frame(obs: _Observer, robots: tuple[int, ...], state: tuple[int, ...], event: Event | None) -> Frame:
    """The frame of the decision ``event`` at ``state`` (None: the final state)."""
    enabled = event.enabled if event is not None and event.enabled is not None else ()
    disabled = []
    for robot, cell in zip(robots, state):
        states = obs.at(robot, cell)
        if event is None or event.enabled is None or not states:
            continue
        for lab, target in sorted(obs.offered(robot, states)):
            if lab not in enabled:
                disabled.append((robot, lab, cell, target))
    if event is None:
        return Frame(robots, state)
    fired = event.label
    rid = obs.owner.get(fired) if fired is not None else None
    direction = obs.models[rid].direction.get(fired, "") if rid is not None and fired is not None else ""
    sup = event.supervisor_states if event.supervisor_states is not None else max(event.sizes, default=0)
    return Frame(robots, state, sup, event.window_states, enabled, fired, rid, direction, tuple(sorted(disabled)))


def replay_frames(robots: Sequence[RobotModel], trace: Trace) -> list[Frame]:
    """The frames of ``trace``: every decision, then the final state unless
    the last decision already shows it (a halt)."""
    obs = _Observer(robots)
    out = []
    for (ids, cells), event in zip(trace.states(), trace.events):
        out.append(_frame(obs, ids, cells, event))
        obs.fire(event.label)
    if not trace.events or trace.events[-1].label is not None:
        out.append(_frame(obs, trace.end.robots, trace.end.cells, None))
    return out
