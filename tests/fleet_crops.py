"""Random crops of the MovingAI warehouse with random scenarios, and an
independent replay of a parallel run's trace (tests/test_online_fleet.py,
tests/test_online_late.py).

A crop is a random rectangle of warehouse-10-20-10-2-1 with distinct free
starts and goals drawn here, imported with the importer's model functions.
:func:`replay` checks a run's events tick by tick, independently of the run
loop: every move is one of its robot's model, each robot's moves chain,
every robot is delivered, and at no tick do two robots hold one cell (a
robot moving between two grid cells holds both).
"""

from __future__ import annotations

import random
from pathlib import Path

from lookahead_dsl.importers import Agent, Crop, movingai_model, read_map
from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.semantics.model import Lookahead
from lookahead_dsl.warehouse import robot_models

MAP = Path(__file__).resolve().parent.parent / "benchmarks" / "data" / "warehouse-10-20-10-2-1.map"
LINE = Lookahead(3, "optimistic", "local", guard="rescue", choice="progress")


def random_instance(seed: int, line: Lookahead = LINE):
    rng = random.Random(seed)
    grid = read_map(str(MAP))
    w, h = rng.randint(14, 30), rng.randint(8, 16)
    x0, y0 = rng.randint(0, grid.width - w), rng.randint(0, grid.height - h)
    crop = Crop(x0, y0, x0 + w - 1, y0 + h - 1)
    free = [(x, y) for y in range(crop.y0, crop.y1 + 1) for x in range(crop.x0, crop.x1 + 1) if grid.is_free(x, y)]
    k = min(rng.randint(8, 24), len(free) // 3)
    starts, goals = rng.sample(free, k), rng.sample(free, k)
    agents = [Agent(i + 1, 0, s, g, 0.0) for i, (s, g) in enumerate(zip(starts, goals))]
    model = movingai_model(grid, agents, crop=crop, lookahead=line).model
    return model, robot_models(model)


def replay(sup: OnlineSupervisor, trace, ticks: int) -> int:
    """Check the run's trace tick by tick (see the module docstring); the moves checked."""
    ordered = sorted(trace.events, key=lambda e: e.tick)  # stable: a tick's instant moves first
    state = {r: sup.robot_model(r).automaton.initial for r in sup.robot_ids}
    by_tick: dict[int, list] = {}
    for e in ordered:
        rm = sup.robot_model(e.robot)
        target = rm.automaton.delta[state[e.robot]].get(e.label)
        assert target is not None and (rm.cells[state[e.robot]], rm.cells[target]) == (e.source, e.target), e
        state[e.robot] = target
        by_tick.setdefault(e.tick, []).append(e)
    assert all(s in sup.robot_model(r).automaton.marked for r, s in state.items())
    occupancy(sup, by_tick, ticks)
    return len(ordered)


def occupancy(sup: OnlineSupervisor, by_tick: dict, ticks: int) -> None:
    """At no tick two robots in one cell (moving robots hold both cells)."""
    exempt = sup.mutex.exempt
    position: dict[int, int | None] = {r: None for r in sup.robot_ids}
    for t in range(ticks + 1):
        moving: dict[int, tuple[int, int]] = {}
        for e in by_tick.get(t, []):
            if e.source in exempt or e.target in exempt:
                position[e.robot] = None if e.target in exempt else e.target
            else:
                moving[e.robot] = (e.source, e.target)  # holds both cells during tick t
        cells: dict[int, int] = {}
        for r, c in position.items():
            for cell in moving.get(r, (c,) if c is not None else ()):
                assert cells.setdefault(cell, r) == r, f"tick {t}: robots {cells[cell]} and {r} in cell {cell}"
        for r, (_, dst) in moving.items():
            position[r] = dst
