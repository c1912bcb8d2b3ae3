"""The paper's section 3.4 on the shipped specs (N = 3, optimistic, window)."""

from __future__ import annotations

from pathlib import Path

import pytest

from lookahead_dsl import api

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "specs" / "paper_case_study.des"
REMARK2 = ROOT / "specs" / "paper_remark2.des"


@pytest.fixture(scope="module")
def case():
    return api.load(str(CASE))


def _decide(model, cells, **kw):
    sup = api.OnlineSupervisor(model, **kw)
    return sup.decide(sup.state_at(cells))


@pytest.mark.parametrize("factor", [True, False])
def test_start_state_numbers(case, factor):
    d = _decide(case, (7, 4, 1), factor=factor)
    assert d.window_states == (7, 4, 7)
    assert d.enabled == (15, 23, 33, 35)
    assert d.supervisor_states == 101  # the paper prints 108 (see docs/online.md)
    # the shared cells 4..7 belong to robots 1 and 2 (the paper names 2 and 3)
    assert {c for c, pair in d.collisions if pair == (1, 2)} == {4, 5, 6, 7}
    assert 17 not in d.enabled


def test_paper_108_is_the_next_state(case):
    """108 is |SUP| one smallest-label event later, with the same gamma."""
    d = _decide(case, (17, 4, 1))
    assert (d.supervisor_states, d.enabled) == (108, (15, 23, 33, 35))


@pytest.mark.parametrize("factor", [True, False])
def test_collision_avoidance_state(case, factor):
    d = _decide(case, (22, 27, 26), factor=factor)
    assert d.window_states == (4, 8, 4)
    assert d.supervisor_states == 68
    assert d.enabled == (15, 25)
    assert {c for c, _ in d.collisions} == {26, 27}


def test_whole_run_smallest_label(case):
    run = api.run(case)
    assert run.outcome == "delivered"
    assert run.events_fired == 53
    assert run.max_supervisor_states == 168
    assert run.final_state == (71, 71, 71)


def test_largest_label_halts_at_0_0_24(case):
    run = api.run(case, choice="largest")
    assert run.outcome == "blocked"
    assert run.events_fired == 6
    assert run.final_state == (0, 0, 24)
    last = run.steps[-1]
    assert last.enabled == () and last.fired is None
    assert run.reason and run.robots_involved


@pytest.mark.parametrize("factor", [True, False])
def test_remark2_fourth_robot(factor):
    model = api.load(str(REMARK2))
    d = _decide(model, (22, 27, 26, 10), factor=factor)
    assert d.window_states == (4, 8, 4, 7)
    assert d.enabled == (15, 25, 45, 47)
    # robot 4 is independent inside the window: 68 x 7 (the paper prints 68)
    assert d.supervisor_states == 476 == 68 * 7


def test_no_collision_in_the_whole_run(case):
    run = api.run(case)
    for step in run.steps:
        grid = [c for c in step.state if c not in (0, 71)]
        assert len(grid) == len(set(grid))
