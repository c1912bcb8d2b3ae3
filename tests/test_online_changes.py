"""Changes during a run: arrivals, failures, blocked cells; only affected models rebuilt."""

from __future__ import annotations

from pathlib import Path

from lookahead_dsl import api
from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from lookahead_dsl.semantics.model import Change, Robot, Task
from dataclasses import replace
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


def test_changes_spec_runs_to_delivery_with_rescue():
    model = api.load(str(ROOT / "specs" / "warehouse_changes.des"))
    run = api.run(model, attitude="optimistic", guard="rescue")
    assert run.outcome == "delivered"
    notes = [c for s in run.steps for c in s.changes]
    assert notes == ["robot 4 arrives", "robot 1 gets 1 more task(s)",
                     "robot 3 fails and stays at cell 24 as an obstacle", "cell 44 blocked"]
    _grid_cells_distinct(run)
