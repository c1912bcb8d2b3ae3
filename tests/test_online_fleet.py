"""Robots moving at once with the ``local`` reading, on crops of the MovingAI warehouse.

Random rectangles of warehouse-10-20-10-2-1 with random scenarios (distinct
free starts and goals, drawn here), imported with the importer's model
functions, run by ``online.parallel.run_parallel``; the run's events are
replayed independently, tick by tick: every move is one of its robot's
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


def _replay(sup: OnlineSupervisor, events, ticks: int) -> int:
    """Check the run tick by tick (see the module docstring); the moves checked."""
    exempt = sup.mutex.exempt
    ordered = sorted(events, key=lambda ev: ev.move.tick)  # stable: a tick's instant moves first
    at = {r: sup.robot_model(r).automaton.initial for r in sup.robot_ids}
    held: dict[int, dict[int, int]] = {}  # tick -> cell -> robot
    moving_at: dict[int, set[int]] = {}
    for ev in ordered:
        m = ev.move
        g, cells = sup.robot_model(m.robot).automaton, sup.robot_model(m.robot).cells
        assert at[m.robot] == m.source and g.delta[m.source].get(m.label) == m.target, m
        assert (cells[m.source], cells[m.target]) == (m.src, m.dst), m
        at[m.robot] = m.target
        if m.src not in exempt and m.dst not in exempt:
            moving_at.setdefault(m.tick, set()).add(m.robot)
            for c in (m.src, m.dst):
                other = held.setdefault(m.tick, {}).setdefault(c, m.robot)
                assert other == m.robot, f"tick {m.tick}: robots {other} and {m.robot} both hold cell {c}"
    assert all(s in sup.robot_model(r).automaton.marked for r, s in at.items())
    # robots standing still hold their cell too
    position = {r: None for r in sup.robot_ids}
    by_tick: dict[int, list] = {}
    for ev in ordered:
        by_tick.setdefault(ev.move.tick, []).append(ev.move)
    for t in range(ticks + 1):
        for m in by_tick.get(t, []):
            if m.src in exempt or m.dst in exempt:
                position[m.robot] = None if m.dst in exempt else m.dst
        cells: dict[int, int] = dict(held.get(t, {}))
        for r, c in position.items():
            if c is not None and r not in moving_at.get(t, ()):
                assert cells.setdefault(c, r) == r, f"tick {t}: robots {cells[c]} and {r} in cell {c}"
        for m in by_tick.get(t, []):
            if m.src not in exempt and m.dst not in exempt:
                position[m.robot] = m.dst
    return len(ordered)


@pytest.mark.parametrize("seed", range(6))
def test_parallel_local_runs_on_random_crops_are_safe_and_deliver(seed):
    model, rms = _random_instance(seed)
    sup = OnlineSupervisor(model, rms)
    assert sup.settings.reading == "local"
    outcome, events, ticks, _ = run_parallel(sup, max_ticks=2000)
    assert outcome == "delivered"
    assert _replay(sup, events, ticks) == len(events) >= 2 * len(model.robots)
