"""Changes during a run (the paper's Remark 2): robots arriving, failing, cells blocked.

Each :class:`~lookahead_dsl.semantics.model.Change` takes effect when its
event count is reached.  Only the robot models a change touches are rebuilt:

- ``arrive``: the new robot's model is built and it joins at its waiting
  state; a robot already in the run (at work or delivered) gets its new
  tasks after the old ones, replanned from where it stands
  (``resume_model``; a delivered robot goes back onto its last goal).
- ``fail``: the robot leaves the supervisor; with ``mode="obstacle"`` its
  cell becomes an obstacle that no robot may enter, handled like a blocked
  cell (the robots whose way it was are replanned around it).
- ``block``: the cell becomes an obstacle; every robot whose remaining model
  uses it is replanned around it from where it stands
  (``resume_model(..., blocked=...)``; a robot standing on the cell may
  leave it but not come back); a robot with no way around keeps its model
  and may not enter the cell (the run then reports it blocked).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Iterable, Protocol, Sequence

from ..diagnostics import DiagnosticError
from ..semantics.model import Change, Model
from .robot import RobotAutomaton, initial_state
from .supervisor import OnlineSupervisor


class Builder(Protocol):
    """Builds robot ``rid``'s model avoiding ``blocked``; with ``current`` and
    ``state``, the rest of its tasks from that state of its current model."""

    def __call__(
        self,
        model: Model,
        rid: int,
        blocked: frozenset[int] = ...,
        current: RobotAutomaton | None = None,
        state: int | None = None,
    ) -> RobotAutomaton: ...


def _default_builder(
    model: Model,
    rid: int,
    blocked: frozenset[int] = frozenset(),
    current: RobotAutomaton | None = None,
    state: int | None = None,
) -> RobotAutomaton:
    """A robot's model; with ``current`` and ``state``, the rest of its tasks from there."""
    from ..warehouse.robots import RobotModel, resume_model, robot_model

    robot = model.robot(rid)
    if robot is None:
        raise ValueError(f"no robot {rid}")
    if current is not None and state is not None:
        if not isinstance(current, RobotModel):
            raise TypeError(f"robot {rid}: only a warehouse robot model can be replanned, not {type(current).__name__}")
        return resume_model(model, robot, current, state, blocked=blocked)
    return robot_model(model, robot, blocked=blocked)


class ChangeApplier:
    """Applies a model's changes to a supervisor and its current state."""

    def __init__(self, sup: OnlineSupervisor, changes: Sequence[Change], builder: Builder | None = None) -> None:
        self.sup = sup
        self.model = sup.model
        self.todo = sorted(changes, key=lambda c: c.step)
        self.build = builder or _default_builder
        self.blocked: set[int] = set(sup.obstacles)

    @property
    def pending(self) -> bool:
        return bool(self.todo)

    def apply(self, count: int, state: tuple[int, ...]) -> tuple[tuple[int, ...], tuple[str, ...]]:
        """Apply every change due at ``count`` events; returns (state, descriptions)."""
        done = []
        while self.todo and self.todo[0].step <= count:
            state, what = self._one(self.todo.pop(0), state)
            done.append(what)
        return state, tuple(done)

    def skip_to_next(self, state: tuple[int, ...]) -> tuple[int, ...]:
        """Everything is delivered before the next change is due: apply it now."""
        if not self.todo:
            return state
        state, _ = self._one(self.todo.pop(0), state)
        return state

    def _one(self, c: Change, state: tuple[int, ...]) -> tuple[tuple[int, ...], str]:
        if c.kind == "arrive" and c.robot is not None:
            return self._arrive(c, state)
        if c.kind == "fail":
            return self._fail(c, state)
        if c.kind == "block" and c.cell is not None:
            return self.block((c.cell,), state), f"cell {c.cell} blocked"
        raise ValueError(f"unknown change {c.kind!r}")

    def _positions(self, state: Sequence[int]) -> dict[int, int]:
        return dict(zip(self.sup.robot_ids, state))

    def _rebuild_from(self, pos: dict[int, int]) -> tuple[int, ...]:
        return tuple(pos[r] for r in self.sup.robot_ids)

    def _arrive(self, c: Change, state: tuple[int, ...]) -> tuple[tuple[int, ...], str]:
        robot = c.robot
        assert robot is not None
        added = len(robot.tasks)
        pos = self._positions(state)
        old = self.model.robot(robot.id)
        present = robot.id in pos  # in the run: at work or delivered
        if old is not None and present:  # more tasks, after its own
            robot = replace(old, tasks=old.tasks + robot.tasks)
        others = tuple(r for r in self.model.robots if r.id != robot.id)
        self.model = replace(self.model, robots=others + (robot,))
        self.sup.model = self.model
        blocked = frozenset(self.blocked)
        if present:  # it goes on from where it stands, not from its parking spot
            rm = self.build(self.model, robot.id, blocked, self.sup.robot_model(robot.id), pos[robot.id])
            what = f"robot {robot.id} gets {added} more task(s)"
        else:
            rm = self.build(self.model, robot.id, blocked)
            what = f"robot {robot.id} arrives" if old is None else f"robot {robot.id} starts new task(s)"
        self.sup.replace_robot(rm)
        pos[robot.id] = initial_state(rm)
        return self._rebuild_from(pos), what

    def _fail(self, c: Change, state: tuple[int, ...]) -> tuple[tuple[int, ...], str]:
        rid = c.robot_id if c.robot_id is not None else (c.robot.id if c.robot else None)
        pos = self._positions(state)
        if rid is None or rid not in pos:
            return state, f"robot {rid} fails (not running)"
        cell = self.sup.robot_model(rid).cells[pos.pop(rid)]
        self.sup.remove_robot(rid)
        state = self._rebuild_from(pos)
        if c.mode == "obstacle" and cell not in self.sup.mutex.exempt:
            # like a blocked cell: the robots whose way it was go round it
            return self.block((cell,), state), f"robot {rid} fails and stays at cell {cell} as an obstacle"
        return state, f"robot {rid} fails and is removed"

    def block(self, cells: Iterable[int], state: tuple[int, ...], keep: Iterable[int] = ()) -> tuple[int, ...]:
        """Make ``cells`` obstacles and replan, from ``state``, every robot not in
        ``keep`` that could still enter one of them; returns the new state."""
        cells = frozenset(cells)
        keep = frozenset(keep)
        self.blocked |= cells
        pos = self._positions(state)
        for rid in self.sup.robot_ids:
            rm = self.sup.robot_model(rid)
            if rid in keep or not cells & self.sup.guard.reach_cells(rid, pos[rid]):
                continue
            try:
                new = self.build(self.model, rid, frozenset(self.blocked), rm, pos[rid])
            except DiagnosticError:
                continue  # no way around: it keeps its model and may not enter the cell
            self.sup.replace_robot(new)
            pos[rid] = initial_state(new)
        self.sup.set_obstacles(self.blocked)
        return self._rebuild_from(pos)
