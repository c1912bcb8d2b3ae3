"""Safety over random warehouses: no two robots ever share a grid cell, and
every run ends delivered or blocked with a reason (1,200 cases, of which at
least 1,000 distinct warehouses with their tasks).

The cases come from a generator of the tests' own, seeded by the case number,
so the set of instances is the same on every machine and with every release of
every library: case ``i`` is ``instance(i)``, and a failure names its seed."""

from __future__ import annotations

import random

import pytest

from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from tests.online_instances import first_model

CASES = 1200
BLOCKS = 12


def instance(seed: int) -> dict:
    """Case ``seed``: a random warehouse with its tasks and random settings."""
    rng = random.Random(seed)
    robots = rng.choice([2, 3, 4])
    n = rng.choice([1, 2, 3, 4] if robots < 4 else [1, 2])
    rows, cols = rng.randint(5, 6), rng.randint(4, 7)
    return dict(
        model=first_model(rng, robots, rows, cols),
        n=n,
        attitude=rng.choice(["optimistic", "conservative"]),
        reading=rng.choice(["window", "horizon"]),
        choice=rng.choice(["smallest", "largest", "random", "progress"]),
        decompose=rng.random() < 0.5,
        guard=rng.choice(["off", "off", "filter", "rescue"]),
    )


def _check_run(run, sup):
    exempt = sup.mutex.exempt
    for step in run.steps:
        grid = [c for c in step.state if c not in exempt]
        assert len(grid) == len(set(grid)), f"collision at {step.state}"
    final = [c for c in run.final_state if c not in exempt]
    assert len(final) == len(set(final))
    assert run.outcome in ("delivered", "blocked")
    if run.outcome == "delivered":
        assert all(c == sup.model.warehouse.delivery_cell for c in run.final_state)
    else:
        assert run.reason and run.robots_involved
        assert run.steps[-1].enabled == () and run.steps[-1].fired is None


@pytest.mark.parametrize("block", range(BLOCKS))
def test_runs_are_safe_and_end_with_an_answer(block):
    for seed in range(block, CASES, BLOCKS):
        case = instance(seed)
        model, rms = case.pop("model")
        sup = OnlineSupervisor(model, rms, **case)
        run = run_supervisor(sup)
        try:
            _check_run(run, sup)
            if case["guard"] == "rescue":
                assert run.outcome == "delivered"
        except AssertionError as e:
            raise AssertionError(f"instance({seed}) {case}: {e}") from e


def test_the_instances_are_1000_distinct_warehouses():
    """Small grids could repeat; the 1,200 cases hold 1,000 distinct ones or more (1,200 today)."""
    seen = {(m.warehouse, m.robots) for m, _ in (instance(seed)["model"] for seed in range(CASES))}
    assert len(seen) >= 1000, len(seen)
