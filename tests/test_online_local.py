"""The ``local`` reading against the monolithic ``window`` answer and the kernel.

A differential test on random small warehouses (lookahead_dsl/warehouse/instances.py):
at every state of random walks the local gamma(q) equals the conjunction of
the kernel's local supervisors (tests/local_check.py), contains the
``window`` reading's gamma(q), and equals it wherever the kernel finds the
local supervisors nonconflicting.  Closed-loop runs with the guard keep the
safety property and deliver; the pair rule for moves in flight agrees with
a brute-force check on the kernel.
"""

from __future__ import annotations

import random
from collections import Counter
from itertools import permutations

import pytest

from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from lookahead_dsl.warehouse.instances import some_model
from tests.local_check import KernelLocal, kernel_local_pair_safe


def _walk_states(sup: OnlineSupervisor, rng: random.Random, steps: int):
    q = sup.initial_state()
    for _ in range(steps):
        yield q
        d = sup.decide(q)
        if not d.enabled or sup.delivered(q):
            return
        q = sup.step(q, rng.choice(d.enabled))


def _instance(seed: int):
    rng = random.Random(seed)
    return rng, some_model(seed, rng.randint(2, 4), rng.randint(4, 6), rng.randint(4, 6))


def test_local_reading_against_the_monolithic_answer_and_the_kernel():
    seen = Counter()
    for seed in range(12):
        rng, (model, rms) = _instance(seed)
        win = OnlineSupervisor(model, rms, reading="window")
        loc = OnlineSupervisor(model, rms, reading="local")
        for q in _walk_states(loc, rng, 40):
            ours, mono = set(loc.decide(q).enabled), set(win.decide(q).enabled)
            kernel = KernelLocal(loc, q)
            assert ours == kernel.gamma(), (seed, loc.cells(q))
            assert mono <= ours, (seed, loc.cells(q))  # SUP(q) lies inside every SUP_c(q)
            nonconflicting = kernel.nonconflicting()
            if nonconflicting:
                assert ours == mono, (seed, loc.cells(q))
            seen[nonconflicting, ours == mono] += 1
    # the sample holds both kinds of state, and states where the readings differ
    assert seen[True, True] >= 50 and seen[False, False] >= 20, seen


def test_local_sizes_are_listed_per_local_supervisor():
    _, (model, rms) = _instance(3)
    sup = OnlineSupervisor(model, rms, reading="local")
    d = sup.decide(sup.initial_state())
    assert len(d.group_supervisor_states) == len(d.groups)
    assert d.supervisor_states == sum(d.group_supervisor_states)
    assert all(len(g) >= 2 for g in d.groups)


def _clash_free(sup: OnlineSupervisor, q) -> bool:
    cells = sup.cells(q)
    ids = sup.robot_ids
    return not any(
        cells[i] == cells[j] and sup.mutex.clash(ids[i], ids[j], cells[i])
        for i in range(len(ids))
        for j in range(i + 1, len(ids))
    )


@pytest.mark.parametrize("choice", ["smallest", "progress"])
def test_guarded_local_runs_are_safe_and_deliver(choice):
    outcomes = Counter()
    for seed in range(15):
        _, (model, rms) = _instance(100 + seed)
        sup = OnlineSupervisor(model, rms, reading="local", guard="rescue", choice=choice)
        run = run_supervisor(sup, steps=400)
        q = sup.initial_state()
        for step in run.steps:
            if step.fired is not None:
                q = sup.step(q, step.fired)
                assert _clash_free(sup, q), (seed, sup.cells(q))
        outcomes[run.outcome] += 1
    assert outcomes == Counter({"delivered": 15})


def test_local_pair_rule_agrees_with_a_brute_force_check_on_the_kernel():
    seen = Counter()
    for seed in range(6):
        rng, (model, rms) = _instance(200 + seed)
        sup = OnlineSupervisor(model, rms, reading="local")
        for k, q in enumerate(_walk_states(sup, rng, 30)):
            if k % 3:
                continue
            d = sup.decide(q)
            for a, b in permutations(d.enabled, 2):
                ours = sup.pair_safe(d, a, b)
                assert ours == kernel_local_pair_safe(sup, q, a, b), (seed, sup.cells(q), a, b)
                seen[ours] += 1
    assert seen[True] >= 20 and seen[False] >= 20, seen
