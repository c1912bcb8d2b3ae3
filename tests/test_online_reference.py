"""The specialised product and fixpoint agree with the kernel's truncate + sync + supcon.

Random small warehouses (some directions uncontrollable, so the
controllability part of the fixpoint is exercised), both readings, both
attitudes, N = 1..3, at states along random walks through the plant.
"""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from lookahead_dsl.automata import is_controllable, is_nonblocking
from lookahead_dsl.online import ChungBaseline, OnlineSupervisor, reference_step
from lookahead_dsl.online.conflicts import MutexTable
from lookahead_dsl.warehouse.instances import some_model
from tests.case_study import case_study

DIRS = ["north", "east", "south", "west"]


def _walk(sup, rng, length):
    """States along a random walk of the plant that avoid collisions (and q0)."""
    state = sup.initial_state()
    out = [state]
    for _ in range(length):
        moves = [lab for r, s in zip(sup.robot_ids, state) for lab in sup.robot_model(r).automaton.delta[s]]
        if not moves:
            break
        state = sup.step(state, rng.choice(moves))
        out.append(state)
    return out


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 10**6),
    n=st.integers(1, 3),
    robots=st.integers(2, 3),
    reading=st.sampled_from(["window", "horizon"]),
    attitude=st.sampled_from(["optimistic", "conservative"]),
    unc=st.sets(st.sampled_from(DIRS), max_size=2),
)
def test_agrees_with_kernel(seed, n, robots, reading, attitude, unc):
    rng = random.Random(seed)
    model, rms = some_model(seed, robots, rng.randint(5, 6), rng.randint(4, 6), uncontrollable=frozenset(unc))
    sup = OnlineSupervisor(model, rms, n=n, reading=reading, attitude=attitude, factor=False)
    factored = OnlineSupervisor(model, rms, n=n, reading=reading, attitude=attitude)
    mutex = MutexTable.of_model(model)
    for state in _walk(sup, rng, 12):
        d = sup.decide(state)
        ref = reference_step(rms, state, n, reading, attitude, mutex)
        assert (d.supervisor_states, d.enabled) == (ref.supervisor_states, ref.enabled), sup.cells(state)
        f = factored.decide(state)
        assert (f.supervisor_states, f.enabled) == (d.supervisor_states, d.enabled)


def test_chung_baseline_is_the_horizon_reading():
    """Truncating the full plant equals the horizon product of the windows."""
    model = case_study()
    sup = OnlineSupervisor(model, reading="horizon")
    base = ChungBaseline([sup.robot_model(r) for r in sup.robot_ids], sup.mutex)
    assert base.plant.num_states == 21250
    rng = random.Random(5)
    for state in _walk(sup, rng, 40)[::3]:
        for n in (2, 3):
            for attitude in ("optimistic", "conservative"):
                sup.settings = sup.settings.__class__(n=n, reading="horizon", attitude=attitude)
                sup._sups.clear()
                d = sup.decide(state)
                b = base.step(state, n, attitude)
                assert (d.supervisor_states, d.enabled) == (b.supervisor_states, b.enabled)


def test_sup_is_controllable_and_nonblocking_in_the_kernel():
    """The kernel's own checks on the reference SUP(7,4,1) (the invariant behind 101)."""
    model = case_study()
    sup = OnlineSupervisor(model)
    state = sup.state_at((7, 4, 1))
    ref = reference_step([sup.robot_model(r) for r in sup.robot_ids], state, 3, "window", "optimistic", sup.mutex)
    assert ref.plant_states == 7 * 4 * 7
    assert ref.supervisor_states == 101
    assert is_controllable(ref.plant, ref.supervisor) and is_nonblocking(ref.supervisor)
