"""``oneway`` lanes: robot models take the shortest paths that keep to them.

Random small warehouses with random blocked cells and random lanes: each
robot's model is checked against an independent directed graph built here
from the rule (a move is allowed unless it goes against the direction of a
lane that holds the cell it leaves or the cell it enters): the model's grid
cells are exactly the cells on the graph's shortest paths, each of its
moves is an edge of the graph, and its paths are shortest; a goal the lanes
cut off is E452.  A run with robots moving through a lane keeps to it.
"""

from __future__ import annotations

import random

import networkx as nx
import pytest
from test_warehouse_robots import _paths

from lookahead_dsl.api import load_text, robot_models
from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from lookahead_dsl.online.policy import moves_to_marker

STEP = {"north": (-1, 0), "east": (0, 1), "south": (1, 0), "west": (0, -1)}


def _random_spec(seed: int) -> tuple[str, int, int, set[int], list[tuple[str, set[int]]], list[tuple[int, int]]]:
    rng = random.Random(seed)
    rows, cols = rng.randint(3, 6), rng.randint(3, 7)
    cells = list(range(1, rows * cols + 1))
    blocked = set(rng.sample(cells, rows * cols // 10))
    lanes: list[tuple[str, set[int]]] = []
    way: dict[int, str] = {}
    for _ in range(rng.randint(1, 4)):
        direction = rng.choice(list(STEP))
        if direction in ("east", "west"):
            r = rng.randrange(rows)
            run = {r * cols + c + 1 for c in range(cols)}
        else:
            c = rng.randrange(cols)
            run = {r * cols + c + 1 for r in range(rows)}
        opposite = {"east": "west", "west": "east", "north": "south", "south": "north"}[direction]
        run = {x for x in run if way.get(x) != opposite}
        if run:
            lanes.append((direction, run))
            for x in run:
                way.setdefault(x, direction)
    free = [c for c in cells if c not in blocked]
    robots = []
    for _ in range(2):
        s, g = rng.sample(free, 2)
        robots.append((s, g))
    return _text(rows, cols, blocked, lanes, robots), rows, cols, blocked, lanes, robots


def _text(rows, cols, blocked, lanes, robots) -> str:
    lines = ["warehouse {", f"  grid {rows} x {cols}"]
    if blocked:
        lines.append("  blocked " + " ".join(map(str, sorted(blocked))))
    lines += [f"  oneway {d} " + " ".join(map(str, sorted(run))) for d, run in lanes]
    lines.append("}")
    lines += [f"robot {k} {{ start {s}  goal {g} }}" for k, (s, g) in enumerate(robots, start=1)]
    lines.append("mutex cells except waiting delivery")
    lines.append("lookahead 3 optimistic window guard rescue")
    return "\n".join(lines) + "\n"


def _graph(rows, cols, blocked, lanes) -> nx.DiGraph:
    """The moves the rule allows, built from coordinates (not from the package)."""
    g = nx.DiGraph()
    against: dict[int, set[tuple[int, int]]] = {}
    for d, run in lanes:
        dr, dc = STEP[d]
        for x in run:
            against.setdefault(x, set()).add((-dr, -dc))
    for r in range(rows):
        for c in range(cols):
            a = r * cols + c + 1
            if a in blocked:
                continue
            g.add_node(a)
            for dr, dc in STEP.values():
                if 0 <= r + dr < rows and 0 <= c + dc < cols:
                    b = (r + dr) * cols + (c + dc) + 1
                    if b not in blocked and (dr, dc) not in against.get(a, ()) and (dr, dc) not in against.get(b, ()):
                        g.add_edge(a, b)
    return g


@pytest.mark.parametrize("seed", range(40))
def test_models_take_exactly_the_shortest_paths_that_keep_to_the_lanes(seed):
    text, rows, cols, blocked, lanes, robots = _random_spec(seed)
    g = _graph(rows, cols, blocked, lanes)
    reachable = all(nx.has_path(g, s, t) for s, t in robots)
    if not reachable:
        with pytest.raises(DiagnosticError) as err:
            robot_models(load_text(text, "lanes.des"))
        assert "E452" in str(err.value)
        return
    model = load_text(text, "lanes.des")
    assert len(model.warehouse.lanes) == len(lanes)
    for rm, (s, t) in zip(robot_models(model), robots):
        auto = rm.automaton
        grid = {rm.cells[q] for q in range(len(auto.delta))} & set(g.nodes)
        on_paths = {x for p in nx.all_shortest_paths(g, s, t) for x in p}
        assert grid == on_paths
        for q, moves in enumerate(auto.delta):
            for t_state in moves.values():
                a, b = rm.cells[q], rm.cells[t_state]
                if a in g and b in g:
                    assert g.has_edge(a, b), (a, b)
        assert moves_to_marker(auto.delta, auto.marked)[auto.initial] == nx.shortest_path_length(g, s, t) + 2


def test_a_run_through_a_lane_keeps_to_it():
    """Two robots that would meet head on in the middle row: the lane sends
    the westbound one round by another row, and the run delivers."""
    text = _text(3, 6, set(), [("east", set(range(7, 13)))], [(7, 12), (12, 7)])
    model = load_text(text, "lane_run.des")
    sup = OnlineSupervisor(model)
    run = run_supervisor(sup)
    assert run.outcome == "delivered"
    g = _graph(3, 6, set(), [("east", set(range(7, 13)))])
    state = sup.initial_state()
    for label in run.fired:
        before = sup.cells(state)
        state = sup.step(state, label)
        for a, b in zip(before, sup.cells(state)):
            if a != b and a in g and b in g:
                assert g.has_edge(a, b), (a, b)


def test_opposite_lanes_on_a_cell_are_found_whatever_lies_between():
    """E310 also when a lane of another axis holds the cell first."""
    text = "warehouse {\n  grid 3 x 5\n  oneway north 8\n  oneway east 6..10\n  oneway west 8\n}\nrobot 1 { start 1  goal 5 }\n"
    with pytest.raises(DiagnosticError) as err:
        load_text(text, "three.des")
    assert "E310" in str(err.value) and "cell 8 is in a lane west and in a lane east" in str(err.value)
    assert load_text(text.replace("  oneway west 8\n", ""), "two.des").warehouse.lanes  # north and east agree


def test_a_rack_passage_against_a_lane_is_refused():
    """A rack entered from above is left downwards: a north lane below it forbids that."""
    text = "warehouse {\n  grid 3 x 3\n  storage 5\n  oneway north 8\n}\nrobot 1 { start 1  item 5  goal 9 }\n"
    with pytest.raises(DiagnosticError) as err:
        robot_models(load_text(text, "rack.des"))
    assert "E452" in str(err.value) and "goes against a `oneway` lane" in str(err.value)
    assert robot_models(load_text(text.replace("north 8", "south 8"), "rack.des"))  # along the lane


@pytest.mark.parametrize("seed", range(20))
def test_slack_models_take_exactly_the_slack_paths_that_keep_to_the_lanes(seed):
    """``slack K`` with lanes: every simple path at most K moves over the
    shortest one on the graph built here, and no other (an enumeration
    that shares nothing with the package's search)."""
    text, rows, cols, blocked, lanes, robots = _random_spec(seed)
    slack = 1 + seed % 3
    text = text.replace("window guard rescue", f"window slack {slack} guard rescue")
    g = _graph(rows, cols, blocked, lanes)
    if not all(nx.has_path(g, s, t) for s, t in robots):
        return  # the shortest-path test above covers the cut-off goal
    model = load_text(text, "lanes.des")
    assert model.lookahead.path == "slack"
    for rm, (s, t) in zip(robot_models(model), robots):
        if s == t:
            continue
        d = nx.shortest_path_length(g, s, t)
        assert _paths(rm, rm.state_of(s), rm.state_of(t)) == _simple_paths(g, s, t, d + slack)


def test_the_slack_estimate_follows_the_lanes():
    """The path-work estimate (E309) counts the moves the lanes allow: a goal
    one move west against a lane is three moves round, and the estimate is
    at least the states the slack search makes on that way (with the
    moves read both ways it would count the one move that is not allowed)."""
    from lookahead_dsl.semantics.work import FlatMoves, slack_states
    from lookahead_dsl.warehouse.grid import distances_to, grid_graph
    from lookahead_dsl.warehouse.paths import _explore

    text = (
        "warehouse {\n  grid 2 x 6\n  oneway east 1..6\n  oneway west 7..12\n}\n"
        "robot 1 { start 2  goal 1 }\nlookahead 3 optimistic window slack 2\n"
    )
    model = load_text(text, "ring.des")
    w = model.warehouse
    moves = FlatMoves.of(w, w.walls())
    assert moves.pred[1] == (7,) and moves.succ[1] == (2, 7)
    (rm,) = robot_models(model)
    assert moves_to_marker(rm.automaton.delta, rm.automaton.marked)[rm.automaton.initial] == 3 + 2
    graph = grid_graph(w)
    dist = distances_to(graph, 1)
    _, edges, _ = _explore(graph, dist, 2, 1, dist[2] + 2, None, False)
    assert len(edges) - 1 <= slack_states(moves, 2, 1, 2)


def _simple_paths(g, src, dst, limit):
    """Simple paths of at most ``limit`` moves along the graph's edges."""
    return sorted(tuple(p) for p in nx.all_simple_paths(g, src, dst, cutoff=limit))
