"""Warehouses with tasks without an item (``robot 7 { start 402  goal 8810 }``),
built as Model objects, for the tests of every stage after the parser."""

from __future__ import annotations

import random

from lookahead_dsl.semantics.model import Lookahead, Model, Mutex, Rack, Robot, Task, Warehouse


def small_model(**lookahead) -> Model:
    """A 5 x 7 warehouse, one rack row: robots 1 and 2 without an item, robot
    3 fetches the item at 18 first and then drives on without one.

    ```
     1  2  3  4  5  6  7
     8  9 10 11 12 13 14
    15 16 17 [18] 19 20 21      18: rack
    22 23 ## 25 26 27 28      24: blocked
    29 30 31 32 33 34 35
    ```
    """
    robots = (
        Robot(1, (Task(1, None, 35),)),
        Robot(2, (Task(7, None, 29),)),
        Robot(3, (Task(4, 18, 32), Task(32, None, 14))),
    )
    return Model(
        "itemless.des",
        warehouse=Warehouse(5, 7, racks=(Rack(18),), blocked=frozenset({24})),
        robots=robots,
        mutex=(Mutex(),),
        lookahead=Lookahead(**lookahead),
    )


def random_grid(rng: random.Random, rows: int, cols: int, density: float) -> Warehouse:
    """A warehouse with random blocked cells (no racks)."""
    cells = range(1, rows * cols + 1)
    return Warehouse(rows, cols, blocked=frozenset(c for c in cells if rng.random() < density))


def random_itemless(rng: random.Random, warehouse: Warehouse, robots: int) -> Model:
    """``robots`` robots with distinct random starts and goals on free cells
    (a start and a goal may be walled off from each other)."""
    free = warehouse.free_cells()
    starts = rng.sample(free, robots)
    goals = rng.sample(free, robots)
    return Model(
        "random.des",
        warehouse=warehouse,
        robots=tuple(Robot(k + 1, (Task(starts[k], None, goals[k]),)) for k in range(robots)),
        mutex=(Mutex(),),
    )
