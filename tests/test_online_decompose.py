"""Decomposition: independent groups give the monolithic answer while every
group's SUP is non-empty, and a less halting one when a group's is empty."""

from __future__ import annotations

import random

from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from lookahead_dsl.warehouse.instances import some_model
from tests.case_study import case_study


def test_same_gamma_as_monolithic_on_200_runs():
    """Random runs until 200 of them had every group's SUP non-empty at every
    step; on the other runs' steps with an empty group the monolithic γ is empty."""
    whole = compared = split = empty = seed = 0
    while whole < 200 and seed < 1000:
        run_compared, run_split, run_empty = _compare_run(seed)
        compared += run_compared
        split += run_split
        empty += run_empty
        whole += run_compared > 0 and not run_empty
        seed += 1
    print(
        f"{seed} runs, {whole} with every group's SUP non-empty throughout, {compared} steps "
        f"compared, {split} with several groups, {empty} steps with an empty group"
    )
    assert whole == 200 and compared > 2000 and split > 500 and empty > 0


def _compare_run(seed: int) -> tuple[int, int, int]:
    """Steps compared, of which split into several groups, and steps with an empty group."""
    rng = random.Random(seed)
    robots = rng.choice([2, 3, 3, 4])
    n = rng.choice([2, 3]) if robots < 4 else 2
    model, rms = some_model(seed, robots, 6, rng.randint(6, 9))
    deco = OnlineSupervisor(model, rms, n=n, decompose=True, choice="random", seed=seed)
    mono = OnlineSupervisor(model, rms, n=n, factor=False)
    state = deco.initial_state()
    compared = split = empty = 0
    for _ in range(60):
        d = deco.decide(state)
        if d.delivered or not d.enabled:
            break
        m = mono.decide(state)
        assert len(m.groups) == 1
        if all(size > 0 for size in d.group_supervisor_states):
            assert m.enabled == d.enabled, (seed, deco.cells(state))
            assert m.supervisor_states == d.supervisor_states
            compared += 1
            split += len(d.groups) > 1
        else:
            assert m.enabled == () and m.supervisor_states == 0, (seed, deco.cells(state))
            empty += 1
        state = deco.step(state, rng.choice(d.enabled))
    return compared, split, empty


def test_empty_group_halts_monolithic_but_not_decomposed():
    """At (26,0,11) robots 1 and 3 share their only frontier cell 23."""
    model = case_study()
    mono = OnlineSupervisor(model)
    deco = OnlineSupervisor(model, decompose=True)
    state = mono.state_at((26, 0, 11))
    m, d = mono.decide(state), deco.decide(state)
    assert m.enabled == () and m.supervisor_states == 0
    assert 0 in d.group_supervisor_states
    assert d.enabled and all(deco.robot_of(lab) == 2 for lab in d.enabled)
    assert set(m.robots_involved) == {1, 3} and "23" in m.reason
    single = OnlineSupervisor(model, factor=False).decide(state)
    assert single.enabled == () and single.supervisor_states == 0


def test_decomposed_run_reports_both_sizes():
    run = run_supervisor(OnlineSupervisor(case_study(), decompose=True))
    data = run.to_json(timing=False)
    for step in data["steps"]:
        sizes = step["group_supervisor_states"]
        product = 1
        for s in sizes:
            product *= s
        assert step["supervisor_states"] == product
