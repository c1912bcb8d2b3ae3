"""The path work of a spec, counted before any robot model is built.

Every command that loads a warehouse spec builds each robot's model from
path searches, one per leg of its tasks (``start -> in front of the item``,
``behind the item -> goal``, ``goal -> next start``; a task without an item
is one leg ``start -> goal``).  Their cost is what a spec's size does not
show: a task across a 256 x 256 grid searches 128,520 cells, a thousand
robots on the 161 x 63 MovingAI warehouse 653,351.  :func:`check_path_work`
runs the searches themselves (A* toward the target; no model is built) and
counts the cells they visit, over every robot and leg, and stops with E309
once the count passes :data:`MAX_PATH_CELLS`.

- ``shortest`` paths: the cells the search visits, the same search the
  robot models make (:func:`depths_toward`); a model has at most one state
  per visited cell of each leg and two moves per state.
- ``slack K`` paths: the states the search can make (:func:`slack_states`:
  cells with the moves left and a heading; from ``slack 4`` on, the paths
  themselves), at most :data:`SLACK_NODE_LIMIT` a leg (the search gives up
  there, E452).  A slack state costs about five times a shortest-path cell
  (networkx, and the merging of equivalent states), so it counts
  :data:`SLACK_STATE_CELLS` cells.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Iterator, Protocol

from ..diagnostics import Span
from .model import Model, Robot, Warehouse, fleet
from .report import Report

# The most path cells a spec's robot models may search, over every robot and
# leg.  Near this figure `lookahead check` takes at most about 16 s of CPU
# and 500 MB (one robot's model that large) on the 2-core development
# machine (docs/language.md has the figures); the thousand robots of the
# MovingAI warehouse benchmark search 653,351.
MAX_PATH_CELLS = 1_000_000
# Past this many states one slack leg's search gives up (it grows fast with
# K); from slack 4 on each state also holds the cells its path visited, and
# past this many such cells in all it gives up too.
SLACK_NODE_LIMIT = 200_000
SLACK_VISITED_LIMIT = 4_000_000
SLACK_STATE_CELLS = 5


@dataclass(frozen=True)
class FlatMoves:
    """The moves between the free cells of a grid, in lists indexed by cell.

    ``succ[c]``: the cells one move from ``c`` (north, east, south, west;
    ``()`` for a wall); ``pred[c]``: the cells one move to ``c`` (``succ``
    itself when there are no one-way lanes); ``free[c]``: 1 for a free
    cell; ``row_of``/``col_of``: 0-based coordinates.  Cells are
    1..rows*cols; index 0 is no cell.
    """

    cols: int
    free: bytearray
    succ: list[tuple[int, ...]]
    pred: list[tuple[int, ...]]
    row_of: list[int]
    col_of: list[int]

    @staticmethod
    @lru_cache(maxsize=8)
    def of(warehouse: Warehouse, walls: frozenset[int]) -> FlatMoves:
        """The moves of ``warehouse`` around ``walls``, built once for each
        and shared (never changed: copy ``succ`` to change it)."""
        rows, cols = warehouse.rows, warehouse.cols
        size = rows * cols
        free = bytearray([0]) + bytearray(b"\x01") * size
        for cell in walls:
            if 0 < cell <= size:
                free[cell] = 0
        succ: list[tuple[int, ...]] = [()] * (size + 1)
        for cell in range(1, size + 1):
            if free[cell]:
                col = (cell - 1) % cols
                near = (
                    cell - cols if cell > cols else 0,
                    cell + 1 if col + 1 < cols else 0,
                    cell + cols if cell + cols <= size else 0,
                    cell - 1 if col else 0,
                )
                succ[cell] = tuple(other for other in near if other and free[other] and warehouse.allows(cell, other))
        pred = succ
        if warehouse.lanes:  # one-way lanes: the moves into a cell are not those out of it
            into: list[list[int]] = [[] for _ in succ]
            for a, cells in enumerate(succ):
                for b in cells:
                    into[b].append(a)
            pred = [tuple(p) for p in into]
        return FlatMoves(
            cols,
            free,
            succ,
            pred,
            [(c - 1) // cols for c in range(size + 1)],
            [(c - 1) % cols for c in range(size + 1)],
        )


class Moves(Protocol):
    """What the search reads: :class:`FlatMoves`, or the robot models' grid."""

    @property
    def cols(self) -> int: ...
    @property
    def free(self) -> bytearray: ...
    @property
    def succ(self) -> list[tuple[int, ...]]: ...
    @property
    def pred(self) -> list[tuple[int, ...]]: ...
    @property
    def row_of(self) -> list[int]: ...
    @property
    def col_of(self) -> list[int]: ...


def depths_toward(grid: Moves, source: int, target: int) -> tuple[list[int], int]:
    """Moves from ``source`` (``len(grid.free)``: not searched), exact for
    every cell that can lie on a shortest path to ``target``; and how many
    cells the search visited.

    A* with the Manhattan distance to the target, which is consistent on
    a grid: a move changes it by exactly one, so ``depth + distance``
    stays or grows by two, and two stacks replace the priority queue.
    The search ends once the target's level of that sum is done.  A depth
    that is not exact is too large, never too small, so ``depth[a] ==
    depth[b] - 1`` for neighbours is still exact; and a searched
    neighbour's depth is at most one more, so one comparison skips it.
    """
    cols, succ, row_of, col_of = grid.cols, grid.succ, grid.row_of, grid.col_of
    goal_row, goal_col = row_of[target], col_of[target]
    unseen = len(grid.free)
    depth = [unseen] * unseen
    done = bytearray(unseen)
    depth[source] = 0
    now: list[int] = [source]
    after: list[int] = []
    visited = 0
    while now:
        while now:
            cell = now.pop()
            if done[cell]:
                continue
            done[cell] = 1
            visited += 1
            reach = depth[cell] + 1
            row, col = row_of[cell], col_of[cell]
            for other in succ[cell]:
                if depth[other] <= reach:
                    continue
                depth[other] = reach
                step = other - cell
                if step == cols:
                    closer = row < goal_row
                elif step == -cols:
                    closer = row > goal_row
                else:
                    closer = col < goal_col if step == 1 else col > goal_col
                (now if closer else after).append(other)
        if done[target]:
            break
        now, after = after, []
    return depth, visited


@dataclass(frozen=True)
class _Leg:
    robot: Robot
    span: Span | None
    source: int
    target: int


def _legs(robot: Robot, warehouse: Warehouse) -> Iterator[_Leg]:
    """The path legs of ``robot``'s tasks, in order, as the robot models lay them out."""
    previous: int | None = None
    for task in robot.tasks:
        at = task.span or robot.span
        if previous is not None:
            yield _Leg(robot, at, previous, task.start)
        start = task.start
        if task.item is not None:
            entry, _, exit_ = warehouse.rack_passage(task.item)
            if entry is not None and exit_ is not None:
                yield _Leg(robot, at, task.start, entry)
                start = exit_
        yield _Leg(robot, at, start, task.goal)
        previous = task.goal


def leg_cost(grid: FlatMoves, source: int, target: int, slack: int | None) -> int:
    """The path cells one leg counts (``slack`` None: shortest paths)."""
    if not (grid.free[source] and grid.free[target]):
        return 1  # the robot models report it (E452)
    if slack is None:
        return depths_toward(grid, source, target)[1]
    return SLACK_STATE_CELLS * slack_states(grid, source, target, slack)


def slack_states(grid: Moves, source: int, target: int, slack: int) -> int:
    """At most how many states a ``slack`` leg's search makes (up to
    :data:`SLACK_NODE_LIMIT`, where it gives up).

    Level by level of the moves left, the (cell, heading) pairs a path
    that never reverses can reach with the target still in reach: below
    ``slack 4`` a state is such a pair; from ``slack 4`` on a state is a
    path (it holds the cells visited), so the paths are counted instead.
    """
    dist = _distances_to(grid, target)
    if source not in dist:
        return 1
    paths = slack >= 4
    level: dict[tuple[int, int], int] = {(source, 0): 1}
    total = 1
    for left in range(dist[source] + slack - 1, -1, -1):
        below: dict[tuple[int, int], int] = {}
        for (cell, heading), count in level.items():
            for other in grid.succ[cell]:
                step = other - cell
                if step == -heading or other == target or dist.get(other, left + 1) > left:
                    continue
                below[other, step] = below.get((other, step), 0) + count
        total += sum(below.values()) if paths else len(below)
        if total >= SLACK_NODE_LIMIT:
            return SLACK_NODE_LIMIT
        level = below
    return total


def _distances_to(grid: Moves, target: int) -> dict[int, int]:
    """Moves from every cell that can reach ``target`` (breadth first over the moves into each cell)."""
    dist = {target: 0}
    todo = [target]
    pred = grid.pred
    for cell in todo:
        reach = dist[cell] + 1
        for other in pred[cell]:
            if other not in dist:
                dist[other] = reach
                todo.append(other)
    return dist


def check_path_work(model: Model, report: Report, limit: int = MAX_PATH_CELLS) -> int:
    """The path cells of every robot's legs (the spec's robots and those that
    arrive during a run); E309 at the task where the count passes ``limit``.
    Returns the count (up to where it stopped)."""
    warehouse = model.warehouse
    if warehouse is None:
        return 0
    grid = FlatMoves.of(warehouse, warehouse.walls())
    slack = model.lookahead.slack if model.lookahead.path == "slack" else None
    total = 0
    robots = fleet(model)
    for robot in robots:
        for leg in _legs(robot, warehouse):
            total += leg_cost(grid, leg.source, leg.target, slack)
            if total > limit:
                _too_much(report, leg, total, limit, len(robots))
                return total
    return total


def _too_much(report: Report, leg: _Leg, total: int, limit: int, robots: int) -> None:
    report.error(
        "E309",
        f"the robots' path searches visit more than {limit:,} cells ({total:,} by robot {leg.robot.id}, "
        f"of {robots:,} robots)",
        leg.span,
        f"a spec may search at most {limit:,} cells for its robots' paths: fewer robots or tasks, "
        "shorter legs, or `shortest` paths instead of `slack`",
    )
