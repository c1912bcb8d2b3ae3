"""Robots moving at once with the ``local`` reading, on crops of the MovingAI warehouse.

Random rectangles of warehouse-10-20-10-2-1 with random scenarios (distinct
free starts and goals, drawn here), imported with the importer's model
functions, run by ``online.parallel.run_parallel``; the run's events are
replayed from the run's trace independently, tick by tick: every move is one of its robot's
model, each robot's moves chain, every robot is delivered, and at no tick do
two robots hold one cell (a robot moving between two grid cells holds both).
"""

from __future__ import annotations

import pytest
from fleet_crops import occupancy as _occupancy
from fleet_crops import random_instance as _random_instance
from fleet_crops import replay as _replay

from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.online.parallel import run_parallel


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
