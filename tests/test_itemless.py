"""Tasks without an item through every stage after the parser: robot models,
plant and spec, the offline and online supervisors, replay, firmware, host.

The models are built directly (tests/itemless_instances.py); each stage is
checked against an independent answer: networkx's shortest paths, the
controllability and nonblocking of the supervisor, libFAUDES, the safety of
the run, the programs' gates.
"""

from __future__ import annotations

import json
import random
import subprocess
from dataclasses import replace

import networkx as nx
import pytest
from conftest import ROOT, require_module, require_tool, run_cli
from itemless_instances import random_grid, random_itemless, small_model

from lookahead_dsl import api
from lookahead_dsl.automata import is_controllable, is_nonblocking
from lookahead_dsl.codegen import generate_firmware
from lookahead_dsl.codegen.firmware import errands
from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.export.replay_render import render_replay
from lookahead_dsl.host.fleet import Fleet
from lookahead_dsl.warehouse import grid_graph, robot_model, robot_models
from lookahead_dsl.warehouse.free_grid import FreeGrid
from lookahead_dsl.warehouse.grid import shortest_path_dag
from lookahead_dsl.warehouse.plant import compile_warehouse
from lookahead_dsl.warehouse.robots import resume_model


def _on_shortest_paths(graph: nx.DiGraph, a: int, b: int) -> tuple[set, set]:
    """Cells and moves on some shortest path a -> b, from networkx distances."""
    from_a = nx.single_source_shortest_path_length(graph, a)
    to_b = nx.single_source_shortest_path_length(graph.reverse(copy=False), b)
    length = from_a[b]
    cells = {c for c in from_a if c in to_b and from_a[c] + to_b[c] == length}
    moves = {(x, y) for x, y in graph.edges if x in from_a and y in to_b and from_a[x] + 1 + to_b[y] == length}
    return cells, moves


DELIVERY = 36  # the small warehouse's: 5 * 7 + 1
SPEC = ROOT / "specs" / "itemless.des"  # the same warehouse as text


def _grid_moves(rm) -> set:
    """The moves between grid cells (not from the waiting area, not into the delivery)."""
    ends = {0, rm.cells[rm.delivery]}
    return {
        (rm.cells[s], rm.cells[t])
        for s, _, t in rm.automaton.transitions()
        if rm.cells[s] not in ends and rm.cells[t] not in ends
    }


# --- robot models ------------------------------------------------------------


def test_an_itemless_robot_holds_exactly_its_shortest_paths():
    """0, every cell on every shortest path start -> goal, the delivery: against
    networkx's all_shortest_paths."""
    model = small_model()
    grid = grid_graph(model.warehouse)
    for robot in model.robots[:2]:
        rm = robot_model(model, robot)
        task = robot.tasks[0]
        paths = list(nx.all_shortest_paths(grid, task.start, task.goal))
        assert set(rm.cells) == {c for p in paths for c in p} | {0, DELIVERY}
        assert _grid_moves(rm) == {(a, b) for p in paths for a, b in zip(p, p[1:])}
        delta = rm.automaton.delta
        assert rm.cells[delta[0][robot.id * 10 + 5]] == task.start
        assert rm.cells[delta[rm.state_of(task.goal)][robot.id * 10 + 5]] == DELIVERY
        assert rm.automaton.marked == {rm.delivery}
        assert {p for _, p in rm.part} == {"waiting", "start", "deliver", "delivery"}


def test_itemless_and_item_tasks_chain():
    """Robot 3: start 4 -> front of 18 -> rack 18 -> 25 -> goal 32, then
    without an item 32 -> 14, then the delivery; each leg all shortest paths."""
    model = small_model()
    rm = robot_model(model, model.robot(3))
    grid = grid_graph(model.warehouse)
    legs = [(4, 11), (25, 32), (32, 14)]
    want = {(a, b) for s, t in legs for p in nx.all_shortest_paths(grid, s, t) for a, b in zip(p, p[1:])}
    assert _grid_moves(rm) == want | {(11, 18), (18, 25)}
    parts = {(i, p) for i, p in rm.part}
    assert parts == {
        (0, "waiting"),
        (0, "start"),
        (0, "fetch"),
        (0, "item"),
        (0, "exit"),
        (0, "deliver"),
        (1, "deliver"),
        (1, "delivery"),
    }
    assert len(rm.states_of(32)) == 1  # task 2 starts at goal 32: no approach leg


@pytest.mark.parametrize("seed", range(6))
def test_models_on_random_grids_agree_with_networkx_distances(seed):
    rng = random.Random(seed)
    warehouse = random_grid(rng, 18, 25, 0.25)
    model = random_itemless(rng, warehouse, 12)
    graph = grid_graph(warehouse)
    checked = 0
    for robot in model.robots:
        task = robot.tasks[0]
        if task.goal not in nx.descendants(graph, task.start) | {task.start}:
            with pytest.raises(DiagnosticError) as err:
                robot_model(model, robot)
            assert err.value.diagnostics[0].code == "E452"
            continue
        rm = robot_model(model, robot)
        cells, moves = _on_shortest_paths(graph, task.start, task.goal)
        assert set(rm.cells) - {0, warehouse.delivery_cell} == cells
        assert _grid_moves(rm) == moves
        checked += 1
    assert checked >= 4


@pytest.mark.parametrize("seed", range(25))
def test_free_grid_finds_the_two_search_dag(seed):
    """FreeGrid's A* search and walk back give exactly the DAG of the plain
    two-breadth-first-search form, also with a cell that may not be entered."""
    rng = random.Random(seed)
    rows, cols = rng.randint(1, 12), rng.randint(1, 12)
    warehouse = random_grid(rng, rows, cols, rng.choice([0.0, 0.2, 0.35]))
    free = warehouse.free_cells()
    if len(free) < 2:
        return
    grid, graph = FreeGrid(warehouse), grid_graph(warehouse)
    closed = rng.choice(free)
    sealed, sealed_graph = grid.entered_never(closed), nx.DiGraph(graph)
    sealed_graph.remove_edges_from(list(sealed_graph.in_edges(closed)))
    for _ in range(10):
        a, b = rng.choice(free), rng.choice(free)
        for g, nxg in ((grid, graph), (sealed, sealed_graph)):
            found, dag = g.shortest_paths(a, b), shortest_path_dag(nxg, a, b)
            if dag is None:
                assert found is None
                continue
            levels, edges = found
            assert sorted(edges) == sorted(dag.edges(data="direction"))
            assert {c for level in levels for c in level} == set(dag.nodes)
            depth = nx.single_source_shortest_path_length(nxg, a)
            assert all(depth[c] == d and level == sorted(level) for d, level in enumerate(levels) for c in level)


def test_a_resumed_itemless_robot_replans_around_a_blocked_cell():
    model = small_model()
    robot = model.robot(1)
    rm = robot_model(model, robot)
    state = rm.state_of(9)
    new = resume_model(model, robot, rm, state, blocked={10, 16})
    assert new.cells[0] == 9 and not {10, 16} & set(new.cells)
    graph = grid_graph(model.warehouse, {10, 16})
    cells, moves = _on_shortest_paths(graph, 9, 35)
    assert set(new.cells) - {DELIVERY} == cells and _grid_moves(new) == moves


# --- plant, spec, offline supervisor -----------------------------------------


@pytest.mark.parametrize("uncontrollable", [frozenset(), frozenset({"east"})])
def test_plant_spec_and_supervisor_of_itemless_robots(uncontrollable):
    model = small_model()
    model = replace(model, scheme=replace(model.scheme, uncontrollable=uncontrollable))
    done = compile_warehouse(model)
    sizes = [rm.automaton.num_states for rm in done.robots]
    assert done.plant.num_states == sizes[0] * sizes[1] * sizes[2]  # disjoint alphabets
    assert done.supervisor is not None and not done.supervisor.is_empty()
    assert is_controllable(done.plant, done.supervisor) and is_nonblocking(done.supervisor)
    grid = set(range(1, DELIVERY))
    for automaton in ("SPEC", "SUPER"):
        cells = api.state_cells(done)[automaton]
        assert all(len(set(state) & grid) == sum(c in grid for c in state) for state in cells)


def test_the_offline_supervisor_agrees_with_libfaudes():
    faudes = require_module("faudes")
    from peers import faudes_size, stdout_silenced, to_faudes

    model = small_model()
    model = replace(model, scheme=replace(model.scheme, uncontrollable=frozenset({"east"})))
    done = compile_warehouse(model)
    with stdout_silenced():
        result = faudes.Generator()
        faudes.SupCon(to_faudes(faudes, done.plant), to_faudes(faudes, done.spec), result)
    assert faudes_size(result) == (done.supervisor.num_states, done.supervisor.num_transitions)
    assert faudes.LanguageEquality(result, to_faudes(faudes, done.supervisor))


# --- online run and replay ----------------------------------------------------


@pytest.mark.parametrize(
    "settings",
    [
        dict(),
        dict(reading="horizon", decompose=True, guard="rescue"),
    ],
)
def test_the_online_run_delivers_itemless_robots_safely(settings):
    model = small_model(**settings)
    run = api.run(model)
    assert run.outcome == "delivered"
    for step in run.steps:
        cells = [c for c in step.state if c not in (0, DELIVERY)]
        assert len(cells) == len(set(cells)), step.state
    # Every move is on a shortest path: in and out, plus the grid distances
    # (robot 3: 4 -> 11, the rack 11 -> 18 -> 25, 25 -> 32 -> 14).
    dist = dict(nx.all_pairs_shortest_path_length(grid_graph(model.warehouse)))
    legs = [(1, 35), (7, 29), (4, 11), (25, 32), (32, 14)]
    assert run.events_fired == sum(dist[a][b] for a, b in legs) + 2 + 3 * 2


def test_the_replay_of_an_itemless_run_names_the_tasks():
    model = small_model()
    run = api.run(model)
    trace = run.to_json(timing=False)
    svg = render_replay(model, robot_models(model), trace, "svg").decode()
    # One task per legend line (robot 3 fetches from 18, then drives on to 14).
    assert ">1 → 35<" in svg and ">4 → 18 → 32<" in svg and ">32 → 14<" in svg
    html = render_replay(model, robot_models(model), trace, "html").decode()
    assert html.count("<svg") >= 1 and "7 → 29" in html


def test_the_grid_picture_badges_no_item():
    from lookahead_dsl.export.grid import grid_dot

    model = small_model()
    text = grid_dot(model, robot_models(model))
    assert "start 1, goal 35" in text and "start 4, item 18, goal 32; start 32, goal 14" in text
    assert ">I1<" not in text and ">I3.1<" in text and ">S1<" in text and ">G2<" in text


# --- firmware -------------------------------------------------------------------


def test_itemless_firmware_has_no_pickup_errand(tmp_path):
    model = small_model()
    assert errands(model.robot(1), 36) == ((36, "drop"),)
    assert errands(model.robot(3), 36) == ((18, "pickup"), (32, "drop"), (36, "drop"))
    generate_firmware(model, tmp_path)
    text = (tmp_path / "robot1" / "main.py").read_text(encoding="utf-8")
    assert '\nERRANDS = ((36, "drop"),)\n' in text
    assert "# Robot 1: start 1, goal 35." in text


def test_itemless_firmware_passes_the_gates(tmp_path):
    """mpy-cross for MicroPython 1.11 and mypy against the pybricks 2.0 stubs."""
    from test_firmware_gates import _mypy

    mpy_cross = require_tool("mpy-cross")
    require_module("mypy")
    generate_firmware(small_model(), tmp_path / "fw")
    programs = sorted((tmp_path / "fw").glob("robot*/main.py"))
    assert len(programs) == 3
    for path in programs:
        done = subprocess.run(
            [
                mpy_cross,
                "-c",
                "1.11",
                "-mcache-lookup-bc",
                "-o",
                str(tmp_path / (path.parent.name + ".mpy")),
                str(path),
            ],
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stderr
    flat = []
    for path in programs:  # mypy wants distinct module names
        copy = tmp_path / f"{path.parent.name}.py"
        copy.write_text(path.read_text(encoding="utf-8"), encoding="utf-8")
        flat.append(copy)
    done = _mypy(flat, tmp_path / "cache")
    assert done.returncode == 0, done.stdout + done.stderr


# --- host ------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(8))
def test_the_host_delivers_itemless_robots_in_any_report_order(seed):
    from test_host_fleet import drive

    model = small_model(reading="horizon", decompose=True, guard="rescue")
    fleet = Fleet(model)
    outcome, records, _ = drive(fleet, random.Random(seed))
    assert outcome == "delivered"
    again = Fleet(model)
    for rec in records:
        again.replay(rec)
    assert again.state == fleet.state and again.fired == fleet.fired


def test_generated_itemless_programs_complete_a_run_against_lookahead_serve(tmp_path):
    """The programs under the fake pybricks, `lookahead serve` of the spec text."""
    from host_support import (
        SERVER_HEARTBEAT,
        Server,
        check_log,
        firmware,
        read_log,
        robot_pose,
        start_fake_robot,
        stop_all,
    )

    model = api.load(str(SPEC))
    server = Server(
        tmp_path,
        "--port",
        "0",
        "--log",
        str(tmp_path / "run.jsonl"),
        "--heartbeat",
        str(SERVER_HEARTBEAT),
        spec="specs/itemless.des",
    )
    fw = firmware(model, tmp_path / "fw", server.port)
    procs = [
        start_fake_robot(
            fw / f"robot{r.id}" / "main.py", robot_pose(model, r.id, 0, "south"), tmp_path / f"trace{r.id}.jsonl"
        )
        for r in model.robots
    ]
    try:
        rc = server.wait(180)
    finally:
        stop_all(procs)
        server.kill()
    assert rc == 0, server.err.read_text()[-2000:]
    figures = check_log(read_log(tmp_path / "run.jsonl"), model)
    assert figures["outcome"] == "delivered" and figures["delivered"] == [1, 2, 3]
    for robot, pickups in ((1, 0), (2, 0), (3, 1)):  # the hooks ran where the tasks say
        trace = [json.loads(x) for x in (tmp_path / f"trace{robot}.jsonl").read_text().splitlines()]
        beeps = [r["frequency"] for r in trace if r["kind"] == "beep"]
        assert beeps.count(880) == pickups and beeps.count(440) == len(model.robot(robot).tasks)


# --- through the .des text ----------------------------------------------------


def test_the_spec_reads_back_as_the_model_built_directly():
    loaded = api.load(str(SPEC))
    built = small_model()
    assert loaded.warehouse == built.warehouse and loaded.robots == built.robots
    assert loaded.mutex == built.mutex and loaded.lookahead == built.lookahead
    assert [t.item for t in loaded.robot(3).tasks] == [18, None]


def test_the_commands_take_the_itemless_spec(tmp_path):
    """synth, run, render --grid, render --replay and firmware, from the text."""
    done = run_cli("synth", SPEC, "--json")
    assert done.returncode == 0, done.stderr
    sizes = json.loads(done.stdout)
    direct = compile_warehouse(small_model())
    assert sizes["supervisor"]["states"] == direct.supervisor.num_states
    assert [sizes["robots"][str(k)]["states"] for k in (1, 2, 3)] == [rm.automaton.num_states for rm in direct.robots]
    done = run_cli("run", SPEC, "--json", "--no-timing")
    assert done.returncode == 0 and json.loads(done.stdout)["outcome"] == "delivered", done.stderr
    assert json.loads(done.stdout) == api.run(small_model()).to_json(timing=False)
    for out in ("grid.svg", "replay.html"):
        args = ["--grid"] if out == "grid.svg" else ["--replay"]
        done = run_cli("render", SPEC, *args, "-o", tmp_path / out)
        assert done.returncode == 0 and (tmp_path / out).stat().st_size > 1000, done.stderr
    done = run_cli("firmware", SPEC, "-o", tmp_path / "fw")
    assert done.returncode == 0, done.stderr
    assert '\nERRANDS = ((36, "drop"),)\n' in (tmp_path / "fw" / "robot1" / "main.py").read_text(encoding="utf-8")
