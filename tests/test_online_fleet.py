"""Robots moving at once with the ``local`` reading, on crops of the MovingAI warehouse.

Random rectangles of warehouse-10-20-10-2-1 with random scenarios (distinct
free starts and goals, drawn here), imported with the importer's model
functions, run by ``online.parallel.run_parallel``; the run's events are
replayed from the run's trace independently, tick by tick: every move is one of its robot's
model, each robot's moves chain, every robot is delivered, and at no tick do
two robots hold one cell (a robot moving between two grid cells holds both).
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from lookahead_dsl.importers import Agent, Crop, movingai_model, read_map
from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.online.parallel import run_parallel
from lookahead_dsl.semantics.model import Lookahead
from lookahead_dsl.warehouse import robot_models

MAP = Path(__file__).resolve().parent.parent / "benchmarks" / "data" / "warehouse-10-20-10-2-1.map"
LINE = Lookahead(3, "optimistic", "local", guard="rescue", choice="progress")


def _random_instance(seed: int):
    rng = random.Random(seed)
    grid = read_map(str(MAP))
    w, h = rng.randint(14, 30), rng.randint(8, 16)
    x0, y0 = rng.randint(0, grid.width - w), rng.randint(0, grid.height - h)
    crop = Crop(x0, y0, x0 + w - 1, y0 + h - 1)
    free = [(x, y) for y in range(crop.y0, crop.y1 + 1) for x in range(crop.x0, crop.x1 + 1) if grid.is_free(x, y)]
    k = min(rng.randint(8, 24), len(free) // 3)
    starts, goals = rng.sample(free, k), rng.sample(free, k)
    agents = [Agent(i + 1, 0, s, g, 0.0) for i, (s, g) in enumerate(zip(starts, goals))]
    model = movingai_model(grid, agents, crop=crop, lookahead=LINE).model
    return model, robot_models(model)


def _replay(sup: OnlineSupervisor, trace, ticks: int) -> int:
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
    _occupancy(sup, by_tick, ticks)
    return len(ordered)


def _occupancy(sup: OnlineSupervisor, by_tick: dict, ticks: int) -> None:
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


@pytest.mark.parametrize("seed", range(6))
def test_parallel_local_runs_on_random_crops_are_safe_and_deliver(seed):
    model, rms = _random_instance(seed)
    sup = OnlineSupervisor(model, rms)
    assert sup.settings.reading == "local"
    run = run_parallel(sup, max_ticks=2000)
    assert run.outcome == "delivered" and run.trace.end.outcome == "delivered"
    assert _replay(sup, run.trace, run.ticks) == len(run.trace.events) >= 2 * len(model.robots)


def test_the_replay_finds_two_robots_in_one_cell():
    """The check above can fail: the same run with one robot's grid move
    sent into the cell another robot leaves in the same tick."""
    from dataclasses import replace

    model, rms = _random_instance(0)
    sup = OnlineSupervisor(model, rms)
    run = run_parallel(sup, max_ticks=2000)
    exempt = sup.mutex.exempt
    by_tick: dict[int, list] = {}
    for e in sorted(run.trace.events, key=lambda e: e.tick):
        by_tick.setdefault(e.tick, []).append(e)
    _occupancy(sup, by_tick, run.ticks)  # the run itself passes
    t, a, b = next(
        (t, a, b)
        for t, es in by_tick.items()
        for a in es
        for b in es
        if a.robot != b.robot and not {a.source, a.target, b.source, b.target} & exempt
    )
    by_tick[t] = [replace(e, target=a.source) if e is b else e for e in by_tick[t]]  # b into a's cell
    with pytest.raises(AssertionError, match="in cell"):
        _occupancy(sup, by_tick, run.ticks)
