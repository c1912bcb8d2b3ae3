"""Random small warehouses: seeded instances for sweeps, tests and benchmarks.

:func:`instance` is the sweeps' generator (``lookahead sweep --instances K``):
instance ``i`` with ``robots`` robots on a ``rows`` x ``cols`` grid is the
first possible draw of ``random.Random(10_000 * robots + i)``, so the same
arguments give the same warehouse on every machine.  Racks sit in rows
2 .. rows-1, item racks have a free cell above and below, robots start on
the top row and end on the bottom row.
"""

from __future__ import annotations

import random
from typing import Any

from ..diagnostics import DiagnosticError
from ..semantics.model import EventScheme, Lookahead, Model, Mutex, Rack, Robot, Task, Warehouse
from .robots import RobotModel, robot_models

__all__ = ["first_model", "instance", "instance_name", "random_model", "some_model"]


def random_model(
    rng: random.Random,
    robots: int,
    rows: int,
    cols: int,
    *,
    racks: int | None = None,
    uncontrollable: frozenset[str] = frozenset(),
    lookahead: Lookahead | None = None,
    name: str = "random.des",
) -> tuple[Model, list[RobotModel]] | None:
    """A warehouse with ``robots`` random tasks, or None when a task is impossible.

    Racks sit in rows 2 .. rows-1 so that every rack has cells above and below.
    """
    n_racks = racks if racks is not None else max(robots + 1, (rows * cols) // 6)
    inner = [r * cols + c + 1 for r in range(1, rows - 1) for c in range(cols)]
    rack_cells = sorted(rng.sample(inner, min(n_racks, len(inner))))
    free = [c for c in range(1, rows * cols + 1) if c not in rack_cells]
    usable = [c for c in rack_cells if c - cols in free and c + cols in free]
    if len(usable) < robots:
        return None
    items = rng.sample(usable, robots)
    top = [c for c in free if c <= cols]
    bottom = [c for c in free if c > (rows - 1) * cols]
    if len(top) < robots or len(bottom) < robots:
        return None
    starts = rng.sample(top, robots)
    goals = rng.sample(bottom, robots)
    model = Model(
        name,
        warehouse=Warehouse(rows, cols, racks=tuple(Rack(c) for c in rack_cells)),
        scheme=EventScheme(uncontrollable=uncontrollable),
        robots=tuple(Robot(k + 1, (Task(starts[k], items[k], goals[k]),)) for k in range(robots)),
        mutex=(Mutex(),),
        lookahead=lookahead or Lookahead(),
    )
    try:
        models = robot_models(model)
    except DiagnosticError:
        return None
    return model, models


def some_model(seed: int, robots: int, rows: int, cols: int, **kw: Any) -> tuple[Model, list[RobotModel]]:
    """The first possible random model from ``seed`` on."""
    return first_model(random.Random(seed), robots, rows, cols, **kw)


def first_model(rng: random.Random, robots: int, rows: int, cols: int, **kw: Any) -> tuple[Model, list[RobotModel]]:
    """The first possible random model that ``rng`` draws."""
    for _ in range(1000):
        got = random_model(rng, robots, rows, cols, **kw)
        if got is not None:
            return got
    raise ValueError(f"no possible {robots}-robot task set on a {rows} x {cols} grid")


def instance_name(robots: int, rows: int, cols: int, index: int | None = None) -> str:
    """``random 6x8 #17`` (one instance) or ``random 6x8`` (the family)."""
    family = f"random {rows}x{cols}"
    return family if index is None else f"{family} #{index}"


def instance(index: int, robots: int, rows: int = 6, cols: int = 8, lookahead: Lookahead | None = None) -> Model:
    """Instance ``index`` of the seeded ``robots``-robot family (see the module)."""
    model, _ = some_model(
        10_000 * robots + index, robots, rows, cols, lookahead=lookahead, name=instance_name(robots, rows, cols, index)
    )
    return model
