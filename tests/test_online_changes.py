"""Changes during a run: arrivals, failures, blocked cells; only affected models rebuilt."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from lookahead_dsl import api
from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from lookahead_dsl.online.changes import ChangeApplier
from lookahead_dsl.semantics.model import Change, Robot, Task
from tests.case_study import case_study

ROOT = Path(__file__).resolve().parent.parent


def _grid_cells_distinct(run, exempt=(0, 71)):
    for s in run.steps:
        grid = [c for c in s.state if c not in exempt]
        assert len(grid) == len(set(grid))


def test_remark2_robot_arrives_during_the_run():
    robot4 = Robot(4, (Task(10, 35, 65),))
    model = replace(case_study(), changes=(Change(step=10, kind="arrive", robot=robot4, robot_id=4),))
    sup = OnlineSupervisor(model)
    before = {r: sup.robot_model(r) for r in sup.robot_ids}
    run = run_supervisor(sup)
    assert run.outcome == "delivered" and run.robots == (1, 2, 3, 4)
    assert run.steps[10].changes == ("robot 4 arrives",) and run.steps[10].robots == (1, 2, 3, 4)
    assert all(sup.robot_model(r) is before[r] for r in (1, 2, 3))  # untouched
    _grid_cells_distinct(run)


def test_failed_robot_left_as_obstacle_is_never_entered():
    model = replace(case_study(), changes=(Change(step=8, kind="fail", robot_id=1, mode="obstacle"),))
    sup = OnlineSupervisor(model, guard="rescue")
    run = run_supervisor(sup)
    # robot 1's cell when it failed: the state after the 8th event
    failed_at = run.steps[8]
    assert failed_at.changes == (f"robot 1 fails and stays at cell {sorted(sup.obstacles)[0]} as an obstacle",)
    obstacle = sorted(sup.obstacles)[0]
    assert run.robots == (2, 3) and run.outcome == "delivered"
    for s in run.steps[8:]:
        assert obstacle not in s.state
    _grid_cells_distinct(run)


def test_failed_robot_removed():
    model = replace(case_study(), changes=(Change(step=5, kind="fail", robot_id=2, mode="remove"),))
    run = api.run(model)
    assert run.robots == (1, 3) and run.outcome in ("delivered", "blocked")
    assert "robot 2 fails and is removed" in run.steps[5].changes


def test_blocked_cell_replans_only_the_robots_that_use_it():
    # cell 43 lies on every way of robot 1 from 42 to 70, and on no other robot's
    model = replace(case_study(), changes=(Change(step=3, kind="block", cell=43),))
    sup = OnlineSupervisor(model)
    before = {r: sup.robot_model(r) for r in sup.robot_ids}
    run = run_supervisor(sup)
    assert run.outcome == "delivered"
    assert sup.robot_model(1) is not before[1]
    assert sup.robot_model(2) is before[2] and sup.robot_model(3) is before[3]
    assert all(43 not in s.state for s in run.steps[3:])
    _grid_cells_distinct(run)


def test_changes_spec_runs_to_delivery_under_its_own_settings():
    model = api.load(str(ROOT / "specs" / "warehouse_changes.des"))
    run = api.run(model)
    assert run.outcome == "delivered"
    notes = [c for s in run.steps for c in s.changes]
    assert notes == [
        "robot 4 arrives",
        "robot 1 gets 1 more task(s)",
        "robot 3 fails and is removed",
        "cell 54 blocked",
    ]
    _grid_cells_distinct(run)
    assert all(54 not in s.state for s in run.steps[50:])


def _changes_spec():
    return api.load(str(ROOT / "specs" / "warehouse_changes.des"))


def test_new_tasks_for_a_delivered_robot_continue_from_the_delivery():
    # The spec's step-30 change (robot 1: start 70, item 59, goal 68) when
    # robot 1 has already delivered: it must set off from the delivery spot
    # where it stands, not from its parking spot (cell 0).
    model = _changes_spec()
    more = next(c for c in model.changes if c.step == 30)
    sup = OnlineSupervisor(model)
    state = sup.state_at([71, 0, 0])
    applier = ChangeApplier(sup, [more])
    state, what = applier.apply(30, state)
    assert what == ("robot 1 gets 1 more task(s)",)
    rm = sup.robot_model(1)
    assert rm.cells[state[0]] == 71 and 0 not in rm.cells
    ((label, nxt),) = rm.automaton.delta[state[0]].items()
    assert rm.direction[label] == "north" and rm.cells[nxt] == 70
    assert len(rm.tasks) == 2 and {59, 49, 69, 68} <= set(rm.cells)
    run = run_supervisor(sup, start=state, changes=ChangeApplier(sup, []))
    assert run.outcome == "delivered"


def test_a_failed_robot_left_as_obstacle_is_gone_round():
    # Robot 2 fails at 24, on robot 1's only shortest way 25 -> 24 -> 23 -> 22;
    # robot 1 is replanned round it (through the top row) and still delivers.
    model = replace(case_study(), robots=case_study().robots[:2])
    sup = OnlineSupervisor(model, guard="rescue")
    state = sup.state_at([25, 24])
    applier = ChangeApplier(sup, [Change(step=0, kind="fail", robot_id=2, mode="obstacle")])
    state, what = applier.apply(0, state)
    assert what == ("robot 2 fails and stays at cell 24 as an obstacle",)
    rm = sup.robot_model(1)
    assert 24 not in rm.cells and rm.cells[state[0]] == 25
    run = run_supervisor(sup, start=state, changes=ChangeApplier(sup, []))
    assert run.outcome == "delivered" and all(24 not in s.state for s in run.steps)


def test_a_cell_blocked_under_a_robot_is_left_and_never_entered_again():
    # Robot 2 of the spec passes 54 twice: on its way to goal 64 and on the
    # way from 64 to the item 55 (above it: 45).  Blocked while it stands on
    # 54, it may leave, but the second visit must go round.
    model = replace(_changes_spec(), changes=())
    sup = OnlineSupervisor(model)
    state = sup.state_at([0, "54:1", 0])
    assert sup.robot_model(2).cells.count(54) == 2
    applier = ChangeApplier(sup, [Change(step=0, kind="block", cell=54)])
    state, _ = applier.apply(0, state)
    rm = sup.robot_model(2)
    assert rm.cells[state[1]] == 54 and rm.cells.count(54) == 1
    assert not any(rm.cells[t] == 54 for s in range(len(rm.cells)) for t in rm.automaton.delta[s].values())
    assert sup.completion(state).possible


def test_the_banker_test_sees_a_cell_the_robot_stands_on_and_must_come_back_to():
    # Without a replan, robot 2 standing on obstacle 54 that its later task
    # needs again cannot finish: the test must say so (it used to leave the
    # robot's own cell out of what it may still enter).
    model = replace(_changes_spec(), changes=())
    sup = OnlineSupervisor(model)
    state = sup.state_at([0, "54:1", 0])
    sup.set_obstacles({54})
    c = sup.completion(state)
    assert not c.possible and 2 in c.stuck
