"""Decomposition: independent groups give the monolithic answer while every
group's SUP is non-empty, and a less halting one when a group's is empty."""

from __future__ import annotations

import random

from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from tests.case_study import case_study
from tests.online_instances import some_model




def test_same_gamma_as_monolithic_on_200_runs():
    compared = runs = split = 0
    for seed in range(200):
        rng = random.Random(seed)
        robots = rng.choice([2, 3, 3, 4])
        n = rng.choice([2, 3]) if robots < 4 else 2
        model, rms = some_model(seed, robots, 6, rng.randint(6, 9))
        deco = OnlineSupervisor(model, rms, lookahead=n, decompose=True, choice="random", seed=seed)
        mono = OnlineSupervisor(model, rms, lookahead=n, factor=False)
        state = deco.initial_state()
        runs += 1
        for _ in range(60):
            d = deco.decide(state)
            if d.delivered or not d.enabled:
                break
            if all(size > 0 for size in d.group_supervisor_states):
                m = mono.decide(state)
                assert len(m.groups) == 1
                assert m.enabled == d.enabled, (seed, deco.cells(state))
                assert m.supervisor_states == d.supervisor_states
                compared += 1
                split += len(d.groups) > 1
            state = deco.step(state, deco_choice(d, rng))
    print(f"{runs} runs, {compared} steps compared, {split} with several groups")
    assert runs == 200 and compared > 2000 and split > 500


def deco_choice(d, rng):
    return rng.choice(d.enabled)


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
