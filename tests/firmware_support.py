"""Shared by the firmware tests: the case study as a Model, routes on the grid."""

from __future__ import annotations

from collections import deque

from lookahead_dsl.semantics.model import (
    DIRECTIONS,
    MOVES,
    OPPOSITE,
    Host,
    Layout,
    Model,
    Rack,
    Robot,
    Task,
    Warehouse,
)

CASE_STUDY_RACKS = (12, 13, 15, 16, 18, 19, 32, 33, 35, 36, 38, 39, 52, 53, 55, 56, 58, 59)
CASE_STUDY_TASKS = {1: (7, 32, 70), 2: (4, 18, 64), 3: (1, 38, 67)}


def case_study_model(file: str = "specs/paper_case_study.des", **robot_fields) -> Model:
    """The paper's 7 x 10 warehouse with its three robots, built in Python."""
    warehouse = Warehouse(rows=7, cols=10, waiting=0, delivery=71, racks=tuple(Rack(c) for c in CASE_STUDY_RACKS))
    robots = tuple(Robot(id=k, tasks=(Task(*task),), **robot_fields) for k, task in sorted(CASE_STUDY_TASKS.items()))
    return Model(file=file, warehouse=warehouse, robots=robots, host=Host(), layout=Layout())


def _shortest(wh: Warehouse, a: int, b: int) -> list[int]:
    """A shortest path a -> b over grid cells, avoiding racks other than a, b."""
    blocked = wh.rack_cells - {a, b}
    prev = {a: a}
    queue = deque([a])
    while queue:
        cell = queue.popleft()
        if cell == b:
            break
        for d in DIRECTIONS:
            nxt = wh.neighbour(cell, d)
            if nxt is not None and nxt not in blocked and nxt not in prev:
                prev[nxt] = cell
                queue.append(nxt)
    path = [b]
    while path[-1] != a:
        path.append(prev[path[-1]])
    return path[::-1]


def direction(wh: Warehouse, a: int, b: int) -> str:
    (ra, ca), (rb, cb) = wh.coords(a), wh.coords(b)
    for d, move in MOVES.items():
        if move == (rb - ra, cb - ca):
            return d
    raise ValueError(f"{a} and {b} are not neighbours")


def route(wh: Warehouse, task: Task, layout: Layout = Layout()) -> list[tuple[int, int, str]]:
    """The (from, to, dir) moves of one task: waiting -> start -> ... -> delivery."""
    above = wh.neighbour(task.item, "north")
    below = wh.neighbour(task.item, "south")
    cells = _shortest(wh, task.start, above)
    cells += [task.item] + _shortest(wh, below, task.goal)
    moves = [(wh.waiting, task.start, OPPOSITE[layout.parking_side])]
    moves += [(a, b, direction(wh, a, b)) for a, b in zip(cells, cells[1:])]
    moves.append((task.goal, wh.delivery_cell, layout.delivery_side))
    return moves
