"""Makespan and sum of costs (lookahead_dsl.online.metrics): a corridor worked out by hand,
and the package's schedule of real runs against the definition done another way (the
longest path of the events' precedence graph, with networkx)."""

from __future__ import annotations

import networkx as nx
import pytest
from conftest import ROOT

from lookahead_dsl import api
from lookahead_dsl.online.metrics import makespan_lower_bound, moves, schedule, schedule_moves

SPEC = str(ROOT / "specs" / "paper_case_study.des")
WAIT, DONE = 0, 99  # the waiting area and the delivery


def test_a_follower_in_a_corridor_trails_by_two_ticks():
    """Robot 1 goes 1 -> 2 -> 3, robot 2 behind it.  By hand: robot 1's grid moves end
    at ticks 1 and 2; robot 2 enters cell 1 once robot 1 has left it (tick 1, no time
    taken), must wait while robot 1 still holds cell 2 (moving 2 -> 3 during tick 2), so
    its grid moves end at 3 and 4.  Makespan 4, sum of costs 2 + 4."""
    events = [(WAIT, 1, 1), (1, 2, 1), (WAIT, 1, 2), (2, 3, 1), (1, 2, 2), (3, DONE, 1), (2, 3, 2), (3, DONE, 2)]
    sched = schedule_moves(events, {WAIT, DONE}, robots=(1, 2, 3))
    assert sched.ends == (0, 1, 1, 2, 3, 2, 4, 4)
    assert sched.finish == {1: 2, 2: 4, 3: 0}  # robot 3 never moved
    assert (sched.makespan, sched.sum_of_costs) == (4, 6)


def test_robots_on_separate_cells_move_at_once():
    events = [(WAIT, 1, 1), (WAIT, 5, 2), (1, 2, 1), (5, 6, 2), (2, 3, 1), (6, 7, 2)]
    sched = schedule_moves(events, {WAIT, DONE})
    assert sched.finish == {1: 2, 2: 2} and sched.makespan == 2 and sched.sum_of_costs == 4


def _longest_path_finish(events, outside):
    """Each event's end by the definition: an event waits for its robot's every earlier
    event and every earlier event touching one of its grid cells; grid moves take one tick."""
    g = nx.DiGraph()
    for i, (a, b, r) in enumerate(events):
        g.add_node(i, cost=int(a not in outside and b not in outside))
        mine = {a, b} - outside
        for j, (a2, b2, r2) in enumerate(events[:i]):
            if r2 == r or mine & ({a2, b2} - outside):
                g.add_edge(j, i)
    end = {}
    for i in nx.topological_sort(g):
        end[i] = g.nodes[i]["cost"] + max((end[j] for j in g.predecessors(i)), default=0)
    return tuple(end[i] for i in range(len(events)))


@pytest.mark.parametrize(
    "choice,seed,guard",
    [("smallest", 0, "rescue"), ("random", 3, "rescue"), ("random", 7, "off"), ("progress", 0, "rescue")],
)
def test_the_schedule_of_a_run_is_the_longest_path_of_its_precedences(choice, seed, guard):
    model = api.load(SPEC)
    sup = api.OnlineSupervisor(model, choice=choice, seed=seed, guard=guard)
    run = api.run_supervisor(sup)
    outside = frozenset(sup.mutex.exempt)
    events = list(moves(run))
    assert len(events) == run.events_fired
    sched = schedule(run, outside)
    assert sched.ends == _longest_path_finish(events, outside)
    for r in run.robots:
        grid = [e for (a, b, who), e in zip(events, sched.ends) if who == r and a not in outside and b not in outside]
        assert sched.finish[r] == max(grid, default=0)
    assert sched.makespan == max(sched.ends, default=0)
    if run.outcome == "delivered":
        bound = makespan_lower_bound([sup.robot_model(r) for r in sup.robot_ids], outside)
        assert bound == 19 <= sched.makespan <= sched.sum_of_costs
