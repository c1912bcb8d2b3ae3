"""The ``late`` choice with robots moving at once (online/late.py).

Safety and delivery on random crops of the MovingAI warehouse, replayed
independently (tests/fleet_crops.py); the must-pass cells of a robot in a
corridor; and the rule's effect on the makespan where it is made for: a
robot with far to go waiting at one end of a corridor one cell wide while
robots with short trips come the other way.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from fleet_crops import LINE, random_instance, replay

from lookahead_dsl.importers import Agent, movingai_model
from lookahead_dsl.importers.movingai import parse_map
from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.online.late import LateRule, ways_from
from lookahead_dsl.online.parallel import run_parallel
from lookahead_dsl.online.policy import ChoicePolicy, moves_to_marker
from lookahead_dsl.warehouse import robot_models

LATE = replace(LINE, choice="late")
WIDTH = 24
# A corridor one cell wide (x = 2..9 on the middle row) between two open areas.
CORRIDOR = (
    f"type octile\nheight 3\nwidth {WIDTH}\nmap\n"
    f"..@@@@@@@@{'.' * (WIDTH - 10)}\n{'.' * WIDTH}\n..@@@@@@@@{'.' * (WIDTH - 10)}\n"
)
# Robot 1 crosses from the top left to the bottom right (25 moves); the
# others come from the right end into the left area (short trips).
FAR = ((0, 0), (23, 2))
SHORT = [((10, 0), (0, 2)), ((11, 0), (1, 2)), ((10, 2), (0, 1)), ((12, 0), (1, 0))]


def _corridor_run(others: int, choice: str):
    grid = parse_map(CORRIDOR, "corridor.map")
    trips = [FAR, *SHORT[:others]]
    agents = [Agent(k + 1, 0, s, g, 0.0) for k, (s, g) in enumerate(trips)]
    model = movingai_model(grid, agents, lookahead=replace(LINE, choice=choice)).model
    sup = OnlineSupervisor(model, robot_models(model))
    run = run_parallel(sup, max_ticks=500)
    return sup, run


def _makespan(sup: OnlineSupervisor, run) -> int:
    """Ticks until the last grid move ends (the moves in and out take none)."""
    exempt = sup.mutex.exempt
    return max(e.tick + 1 for e in run.trace.events if e.source not in exempt and e.target not in exempt)


@pytest.mark.parametrize("seed", range(6))
def test_late_runs_on_random_crops_are_safe_and_deliver(seed):
    model, rms = random_instance(seed, LATE)
    sup = OnlineSupervisor(model, rms)
    assert sup.settings.choice == "late"
    run = run_parallel(sup, max_ticks=2000)
    assert run.outcome == "delivered" and run.trace.end.outcome == "delivered"
    assert replay(sup, run.trace, run.ticks) == len(run.trace.events) >= 2 * len(model.robots)


def _cell(x: int, y: int) -> int:
    return y * WIDTH + x + 1


def _state_at(rm, cell: int) -> int:
    return next(s for s, c in enumerate(rm.cells) if c == cell)


def test_the_must_pass_cells_of_a_robot_before_the_corridor_are_the_corridor():
    sup, _ = _corridor_run(0, "late")
    rm = sup.robot_model(1)
    way = ways_from(rm, _state_at(rm, _cell(0, 1)), sup.mutex.exempt)
    assert way is not None
    # (1..10, 1), the only way east, entered after 1..10 moves; the open area
    # beyond has more than one way, so no cell there is must-pass but the goal
    assert {c: k for c, k in way.must.items() if k <= 10} == {_cell(x, 1): x for x in range(1, 11)}
    assert set(way.must) - {_cell(x, 1) for x in range(1, 11)} == {_cell(23, 2)}
    assert set(way.must) <= set(way.reach) and len(way.reach) > len(way.must)
    assert not set(way.reach) & sup.mutex.exempt


@pytest.mark.parametrize("others", [2, 3, 4])
def test_late_lets_the_far_robot_through_the_corridor_first(others):
    """With ``progress`` robot 1 waits at the corridor's mouth for every robot
    coming the other way; with ``late`` the robots not yet on its way wait
    for it, and the makespan is shorter."""
    sup_p, old = _corridor_run(others, "progress")
    sup_l, new = _corridor_run(others, "late")
    assert old.outcome == new.outcome == "delivered"
    assert replay(sup_l, new.trace, new.ticks) == len(new.trace.events)
    assert _makespan(sup_l, new) < _makespan(sup_p, old)
    first = [max(e.tick for e in run.trace.events if e.robot == 1) for run in (old, new)]
    assert first[1] < first[0]  # robot 1 (the latest) finishes earlier


def test_a_robot_holds_off_only_robots_less_late_that_would_meet_it():
    sup, _ = _corridor_run(1, "late")
    rms = {r: sup.robot_model(r) for r in sup.robot_ids}
    dist = {r: moves_to_marker(rm.automaton.delta, rm.automaton.marked) for r, rm in rms.items()}
    rule = LateRule(rms, dist, sup.mutex.exempt)
    short = rms[2]
    rule.waits(1, _state_at(rms[1], _cell(0, 1)), 0)  # robot 1 waits before the corridor
    s = _state_at(short, _cell(10, 0))
    (t,) = [t for t in short.automaton.delta[s].values() if short.cells[t] == _cell(10, 1)]
    never = lambda _r, _x: False  # noqa: E731
    assert rule.holds_off(2, t, _cell(10, 0), _cell(10, 1), 0, never) == 1
    assert rule.holds_off(2, t, _cell(10, 0), _cell(10, 1), 0, lambda r, x: (r, x) == (1, 2)) is None
    assert rule.holds_off(2, t, _cell(10, 0), _cell(10, 1), 11, never) is None  # held off 11 ticks: enough
    assert rule.held_off() == {1, 2}
    # robot 2 (11 moves left at (10, 1)) does not hold off robot 1 (later)
    rule.waits(2, s, 0)
    (u,) = [u for u in rms[1].automaton.delta[_state_at(rms[1], _cell(0, 1))].values()]
    assert rule.holds_off(1, u, _cell(0, 1), _cell(1, 1), 0, never) is None
    assert rule.moves(1) == {2} and rule.holds_off(2, t, _cell(10, 0), _cell(10, 1), 0, never) is None


def test_late_chooses_as_progress_one_event_at_a_time():
    left = {11: 3, 12: 7, 13: 7, 14: 1}.__getitem__
    assert ChoicePolicy("late").order([11, 12, 13, 14], left) == ChoicePolicy("progress").order([11, 12, 13, 14], left)
    assert ChoicePolicy("late").choose([11, 12, 13, 14], left) == 12
