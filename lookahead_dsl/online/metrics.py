"""Makespan and sum of costs of a run, and the makespan's lower bound.

Only grid moves take time: the move in from the waiting area and the move
out to the delivery take none (the robot still waits for its cell).  Robots
move at once, one tick per grid move; an event starts as soon as its
robot's previous event and every earlier event on one of its cells (in the
run's order) are done, and a moving robot holds both cells, its source and
its target, for the whole tick.  The waiting area and the delivery hold any
number of robots.

- makespan: the tick at which the last grid move ends;
- sum of costs: over the robots, the tick at which each one's last grid
  move ends (a robot that made none costs 0);
- lower bound: the longest of the robots' shortest routes, counted in grid
  moves (:func:`makespan_lower_bound`).

:func:`schedule` reads the :class:`~.run.Run` (its cells per step), so
robots replanned or arriving during the run count as they moved;
:func:`schedule_moves` times any sequence of moves the same way (a plan
made elsewhere, or moves recorded by another front end).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Iterable, Iterator

from .robot import RobotAutomaton, initial_state
from .run import Run

__all__ = ["Schedule", "grid_moves_to_delivery", "makespan_lower_bound", "moves", "schedule", "schedule_moves"]


@dataclass(frozen=True)
class Schedule:
    """When each robot's last grid move of a run ends, in ticks."""

    finish: dict[int, int]  # robot id -> tick of its last grid move (0: none)
    ends: tuple[int, ...] = ()  # the tick each fired event ends (moves in and out take none)

    @property
    def makespan(self) -> int:
        return max(self.finish.values(), default=0)

    @property
    def sum_of_costs(self) -> int:
        return sum(self.finish.values())


def schedule(run: Run, outside: Iterable[int]) -> Schedule:
    """The earliest timing of ``run``'s events in its own order.

    ``outside``: the cells that are not grid cells (the waiting area and the
    delivery, e.g. ``sup.mutex.exempt``).
    """
    return schedule_moves(moves(run), outside, run.robots)


def schedule_moves(
    events: Iterable[tuple[int, int, int]], outside: Iterable[int], robots: Iterable[int] = ()
) -> Schedule:
    """The earliest timing of ``events`` ((source cell, target cell, robot),
    in the order they fired); ``robots`` that never move cost 0."""
    off = frozenset(outside)
    robot_done: dict[int, int] = {}
    cell_free: dict[int, int] = {}
    finish = {r: 0 for r in robots}
    ends = []
    for source, target, robot in events:
        finish.setdefault(robot, 0)
        cells = [c for c in (source, target) if c not in off]
        grid_move = source not in off and target not in off
        t = max([robot_done.get(robot, 0)] + [cell_free.get(c, 0) for c in cells]) + grid_move
        robot_done[robot] = t
        ends.append(t)
        for c in cells:
            cell_free[c] = t
        if grid_move:
            finish[robot] = t
    return Schedule(finish, tuple(ends))


def moves(run: Run) -> Iterator[tuple[int, int, int]]:
    """(source cell, target cell, robot) of every fired event, in order."""
    steps = run.steps
    for k, step in enumerate(steps):
        if step.fired is None:
            continue
        here = dict(zip(step.robots, step.state))
        nxt = steps[k + 1] if k + 1 < len(steps) else None
        there = dict(zip(nxt.robots, nxt.state)) if nxt is not None else dict(zip(run.robots, run.final_state))
        moved = [r for r in step.robots if r in there and there[r] != here[r]]
        if len(moved) == 1:
            robot = moved[0]
            yield here[robot], there[robot], robot


def grid_moves_to_delivery(rm: RobotAutomaton, outside: Iterable[int]) -> int:
    """Fewest grid moves along ``rm``'s automaton from its initial state to a
    marker state (moves into or out of ``outside`` cost nothing); -1 when
    no marker state is reachable."""
    off = frozenset(outside)
    g = rm.automaton
    start = initial_state(rm)
    dist = {start: 0}
    todo = deque([start])
    while todo:
        s = todo.popleft()
        if s in g.marked:
            return dist[s]
        for t in g.delta[s].values():
            w = 0 if rm.cells[s] in off or rm.cells[t] in off else 1
            if t not in dist or dist[s] + w < dist[t]:
                dist[t] = dist[s] + w
                (todo.appendleft if w == 0 else todo.append)(t)
    return -1


def makespan_lower_bound(robot_models: Iterable[RobotAutomaton], outside: Iterable[int]) -> int:
    """The longest shortest route of the robots, in grid moves."""
    off = frozenset(outside)
    return max((grid_moves_to_delivery(rm, off) for rm in robot_models), default=0)
