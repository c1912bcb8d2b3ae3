"""Robot models (eq. (1)-(3)): the paper's sizes and paths, slack, task sequences."""

from __future__ import annotations

from dataclasses import replace

import networkx as nx
import pytest

from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.semantics.model import Model, Rack, Robot, Task, Warehouse
from lookahead_dsl.warehouse import grid_graph, robot_model, robot_models
from tests.case_study import case_study


def _cell_edges(rm, states):
    """(cell, direction, cell) of every move between the given states."""
    return {
        (rm.cells[a], rm.direction[l], rm.cells[b])
        for a, l, b in rm.automaton.transitions()
        if a in states and b in states
    }


def _paths(rm, src, dst):
    """All state paths src -> dst in the (acyclic) automaton, as cell tuples."""
    out, stack = [], [(src, (rm.cells[src],))]
    while stack:
        s, path = stack.pop()
        if s == dst:
            out.append(path)
            continue
        for t in rm.automaton.delta[s].values():
            stack.append((t, path + (rm.cells[t],)))
    return sorted(out)


def test_case_study_sizes():
    models = robot_models(case_study())
    assert [m.automaton.num_states for m in models] == [34, 25, 25]
    for m in models:
        g = m.automaton
        assert m.cells[g.initial] == 0 and g.marked == {m.delivery} and m.cells[m.delivery] == 71
        assert all(e.controllable for e in g.events.values())
        assert sorted(g.events) == [10 * m.robot + o for o in (1, 3, 5, 7)]


@pytest.mark.parametrize("src,dst", [(7, 22), (42, 70)])
def test_robot1_holds_all_shortest_paths(src, dst):
    """Fig. 4/5: every shortest path 7 -> 22 and 42 -> 70, and nothing else."""
    model = case_study()
    rm = robot_model(model, model.robots[0])
    grid = grid_graph(model.warehouse)
    expected = sorted(tuple(p) for p in nx.all_shortest_paths(grid, src, dst))
    assert _paths(rm, rm.state_of(src), rm.state_of(dst)) == expected
    on_paths = {c for p in expected for c in p}
    leg_states = {s for s, c in enumerate(rm.cells) if c in on_paths}
    want = {(a, grid.edges[a, b]["direction"], b) for p in expected for a, b in zip(p, p[1:])}
    assert _cell_edges(rm, leg_states) == want


def test_robot1_states_are_the_paths_plus_three():
    model = case_study()
    rm = robot_model(model, model.robots[0])
    grid = grid_graph(model.warehouse)
    cells = {c for a, b in ((7, 22), (42, 70)) for p in nx.all_shortest_paths(grid, a, b) for c in p}
    assert sorted(rm.cells) == sorted(cells | {0, 32, 71})
    # eq. (2): the four k5 moves outside the paths
    moves = {(rm.cells[a], l, rm.cells[b]) for a, l, b in rm.automaton.transitions()}
    assert {(0, 15, 7), (22, 15, 32), (32, 15, 42), (70, 15, 71)} <= moves


def test_paths_avoid_every_rack():
    model = case_study()
    racks = model.warehouse.rack_cells
    for rm in robot_models(model):
        item = rm.tasks[0].item
        assert {c for c in rm.cells if c in racks} == {item}


def _simple_no_reverse(grid, src, dst, limit):
    """Independent enumeration: simple paths of at most ``limit`` moves that
    never reverse a move."""
    out, stack = [], [(src,)]
    while stack:
        p = stack.pop()
        if p[-1] == dst:
            out.append(p)
            continue
        if len(p) - 1 >= limit:
            continue
        for q in grid.successors(p[-1]):
            if q not in p:
                stack.append(p + (q,))
    return sorted(out)


@pytest.mark.parametrize("slack", [0, 2, 4])
def test_slack_paths_match_enumeration(slack):
    model = case_study(path="slack", slack=slack)
    rm = robot_model(model, model.robots[0])
    grid = grid_graph(model.warehouse)
    for src, dst in ((42, 70),):
        d = nx.shortest_path_length(grid, src, dst)
        expected = _simple_no_reverse(grid, src, dst, d + slack)
        assert _paths(rm, rm.state_of(src), rm.state_of(dst)) == expected


def test_slack_zero_is_shortest():
    a = robot_models(case_study())
    b = robot_models(case_study(path="slack", slack=0))
    for x, y in zip(a, b):
        assert x.cells == y.cells
        assert list(x.automaton.transitions()) == list(y.automaton.transitions())


def test_slack_models_are_acyclic_and_grow():
    sizes = []
    for slack in (0, 2, 4):
        rm = robot_models(case_study(path="slack", slack=slack))[0]
        g = nx.DiGraph((a, b) for a, _, b in rm.automaton.transitions())
        assert nx.is_directed_acyclic_graph(g)
        sizes.append(rm.automaton.num_states)
    assert sizes[0] < sizes[1] < sizes[2]


def _two_task_model():
    base = case_study()
    return Model("two.des", warehouse=base.warehouse, robots=(Robot(1, (Task(7, 32, 70), Task(4, 18, 64))),))


def test_tasks_in_sequence():
    rm = robot_models(_two_task_model())[0]
    g = rm.automaton
    assert rm.cells.count(0) == 1 and rm.cells.count(71) == 1
    # goal 70 of task 1 leads on to start 4 of task 2, not to 71
    at70 = rm.state_of(70)
    assert {rm.cells[t] for t in g.delta[at70].values()} == {60, 69}
    assert rm.cells[g.delta[rm.state_of(64, 3)][15]] == 71
    # cell 44 lies on task 1, the way back up and task 2
    assert rm.occurrence[rm.state_of(44, 1)] == 1 and rm.occurrence[rm.state_of(44, 2)] == 2
    with pytest.raises(ValueError, match="44:1 .. 44:3"):
        rm.state_of(44)
    with pytest.raises(ValueError, match="not 4"):
        rm.state_of(44, 4)


def test_tasks_in_sequence_reach_the_delivery_in_every_order():
    rm = robot_models(_two_task_model())[0]
    g = rm.automaton
    # every state reaches 71, every path passes both items in order
    paths = _paths(rm, g.initial, rm.delivery)
    assert paths and all(p.index(32) < p.index(18) for p in paths)
    assert all(len(p) == len(paths[0]) for p in paths)


def test_rack_entered_from_its_entry_side():
    w = Warehouse(3, 3, racks=(Rack(5, "east"),))
    model = Model("x", warehouse=w, robots=(Robot(1, (Task(1, 5, 7),)),))
    rm = robot_models(model)[0]
    moves = {(rm.cells[a], rm.direction[l], rm.cells[b]) for a, l, b in rm.automaton.transitions()}
    assert (6, "west", 5) in moves and (5, "west", 4) in moves


def test_unreachable_goal_is_a_diagnostic():
    w = Warehouse(3, 3, racks=(Rack(2),), blocked=frozenset({4, 6}))
    model = Model("x", warehouse=w, robots=(Robot(1, (Task(1, 2, 8),)),))
    with pytest.raises(DiagnosticError) as exc:
        robot_models(model)
    assert exc.value.diagnostics[0].code == "E452"


def test_blocked_cells_reroute():
    model = case_study()
    rm = robot_model(model, model.robots[0], blocked={17})
    assert 17 not in rm.cells and 14 in rm.cells


def test_uncontrollable_directions_from_the_scheme():
    from lookahead_dsl.semantics.model import EventScheme

    model = case_study()
    scheme = EventScheme(uncontrollable=frozenset({"south"}))
    model = Model(model.file, warehouse=model.warehouse, robots=model.robots, scheme=scheme)
    g = robot_models(model)[0].automaton
    assert {l for l, e in g.events.items() if not e.controllable} == {15}


def test_parts_follow_the_task():
    rm = robot_models(case_study())[0]
    part = {rm.cells[s]: p for s, p in enumerate(rm.part)}
    assert part[0] == (0, "waiting") and part[7] == (0, "start") and part[24] == (0, "fetch")
    assert part[22] == (0, "fetch") and part[32] == (0, "item") and part[42] == (0, "exit")
    assert part[70] == (0, "deliver") and part[71] == (0, "delivery")


def test_resume_replans_around_a_blocked_cell():
    from lookahead_dsl.warehouse.robots import resume_model

    model = case_study()
    robot = model.robots[0]
    rm = robot_model(model, robot)
    new = resume_model(model, robot, rm, rm.state_of(24), blocked={23})
    assert new.cells[0] == 24 and 23 not in new.cells
    paths = _paths(new, 0, new.delivery)
    assert paths and all(p[0] == 24 and p[-1] == 71 and 32 in p for p in paths)
    # the detour 24 -> 14 -> 4 -> 3 -> 2 -> 1 -> 11 -> 21 -> 22
    assert {14, 4, 1, 11, 21} <= set(new.cells)


def test_resume_in_the_rack_and_at_the_ends():
    from lookahead_dsl.warehouse.robots import resume_model

    model = case_study()
    robot = model.robots[0]
    rm = robot_model(model, robot)
    in_rack = resume_model(model, robot, rm, rm.state_of(32))
    assert in_rack.cells[0] == 32 and in_rack.cells[in_rack.automaton.delta[0][15]] == 42
    assert in_rack.automaton.num_states == 1 + 19 + 1  # item, the paths 42 -> 70, 71
    done = resume_model(model, robot, rm, rm.delivery)
    assert done.cells == (71,) and done.automaton.marked == {0}
    fresh = resume_model(model, robot, rm, 0)
    assert list(fresh.automaton.transitions()) == list(rm.automaton.transitions())


def test_resume_keeps_the_later_tasks():
    from lookahead_dsl.warehouse.robots import resume_model

    model = _two_task_model()
    robot = model.robots[0]
    rm = robot_model(model, robot)
    new = resume_model(model, robot, rm, rm.state_of(48, 1))
    assert new.cells[0] == 48 and 18 in new.cells and new.cells[-1] == 71
    assert {p for _, p in new.part} >= {"deliver", "approach", "fetch", "item", "delivery"}


@pytest.mark.parametrize("path", ["shortest", "slack"])
def test_a_task_may_start_at_the_last_goal(path):
    base = case_study(path=path, slack=2)
    model = Model(
        "x", warehouse=base.warehouse, lookahead=base.lookahead, robots=(Robot(2, (Task(4, 18, 64), Task(64, 55, 61))),)
    )
    rm = robot_models(model)[0]
    assert rm.cells.count(64) >= 2 and rm.cells[-1] == 71
    assert _paths(rm, 0, rm.delivery)


def test_slack_one_equals_shortest_when_the_first_move_goes_north():
    # Start 70 in the bottom row, item 59 entered from 49: every way starts
    # north.  The waiting area is no grid cell, so that is no reversal:
    # `slack 1` (no even detour fits) must give the shortest model, as on a
    # grid every detour is an even number of moves.
    base = case_study()
    robots = (Robot(1, (Task(70, 59, 68),)),)
    shortest = robot_models(Model("x", warehouse=base.warehouse, robots=robots))[0]
    slack = robot_models(
        Model("x", warehouse=base.warehouse, robots=robots, lookahead=case_study(path="slack", slack=1).lookahead)
    )[0]
    assert shortest.cells[shortest.automaton.delta[0][15]] == 70
    assert _paths(slack, 0, slack.delivery) == _paths(shortest, 0, shortest.delivery)
    assert all(p[:3] == (0, 70, 60) for p in _paths(slack, 0, slack.delivery))


def test_resume_at_the_delivery_with_new_tasks_sets_off_from_the_last_goal():
    from lookahead_dsl.warehouse.robots import resume_model

    model = case_study(path="slack", slack=2)
    robot = model.robots[0]  # start 7, item 32, goal 70
    rm = robot_model(model, robot)
    more = replace(robot, tasks=robot.tasks + (Task(70, 59, 68),))
    new = resume_model(model, more, rm, rm.delivery)
    assert new.cells[0] == 71 and 0 not in new.cells  # never back to the parking spot
    assert new.direction[next(iter(new.automaton.delta[0]))] == "north"
    paths = _paths(new, 0, new.delivery)
    assert paths and all(p[:2] == (71, 70) and p[-2:] == (68, 71) and 59 in p for p in paths)
    assert new.automaton.marked == {new.delivery} and new.delivery != 0


@pytest.mark.parametrize("path", ["shortest", "slack"])
def test_resume_with_the_goal_blocked_is_a_diagnostic(path):
    from lookahead_dsl.warehouse.robots import resume_model

    model = case_study(path=path, slack=2)
    robot = model.robots[0]
    rm = robot_model(model, robot)
    with pytest.raises(DiagnosticError, match="no path from cell 42 to cell 70"):
        resume_model(model, robot, rm, rm.state_of(42), blocked={70})
