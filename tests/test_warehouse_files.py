"""The files ``lookahead build`` writes for the case study.

- Golden ADS and DOT files of the paper's three robot models, each paired
  with an invariant: read back, the model holds exactly the shortest paths
  the paper names (robot 1 is Fig. 4: 7 -> 22 and 42 -> 70).
- PLANT.ADS, SPEC.ADS and SUPER.ADS read into libFAUDES: its SupCon of the
  plant and spec is language-equal to our supervisor.
"""

from __future__ import annotations

import json
from pathlib import Path

import networkx as nx
import pytest
from conftest import check_golden, require_module

from lookahead_dsl.automata import isomorph
from lookahead_dsl.cli.build import build_automata, write_all
from lookahead_dsl.formats.ads import read_ads
from lookahead_dsl.warehouse import grid_graph
from tests.case_study import TASKS, case_study
from tests.peers import stdout_silenced, to_faudes

CASES = Path(__file__).parent / "cases" / "warehouse"


@pytest.fixture(scope="module")
def robots_dir(tmp_path_factory):
    named, warnings = build_automata(case_study(), budget=100)  # robots only
    assert [d.code for d in warnings] == ["W401"]
    out = tmp_path_factory.mktemp("robots")
    write_all(named, ["ads", "dot"], out)
    return out


@pytest.mark.parametrize("robot", [1, 2, 3])
@pytest.mark.parametrize("suffix", [".ADS", ".dot", ".json"])
def test_robot_golden(robots_dir, robot, suffix, update_golden):
    name = f"ROBOT{robot}{suffix}"
    check_golden(CASES / name, (robots_dir / name).read_text(), update_golden)


def _paths_between(g, cells, src, dst):
    """Cell sequences of all state paths src -> dst of an acyclic automaton."""
    start = cells.index(src)
    out, stack = [], [(start, (src,))]
    while stack:
        s, path = stack.pop()
        if cells[s] == dst:
            out.append(path)
            continue
        for t in g.delta[s].values():
            stack.append((t, path + (cells[t],)))
    return sorted(out)


@pytest.mark.parametrize("robot", [1, 2, 3])
def test_golden_robot_holds_the_papers_shortest_paths(robot):
    """Independent of our code: the golden ADS plus its state map hold every
    shortest path start -> above(item) and below(item) -> goal, nothing
    else, and the four k5 moves of eq. (2)."""
    g = read_ads(CASES / f"ROBOT{robot}.ADS")
    states = json.loads((CASES / f"ROBOT{robot}.json").read_text())["states"]
    cells = [states[str(i)] for i in range(g.num_states)]
    start, item, goal = TASKS[robot]
    grid = grid_graph(case_study().warehouse)
    legs = [(start, item - 10), (item + 10, goal)]
    for a, b in legs:
        expected = sorted(tuple(p) for p in nx.all_shortest_paths(grid, a, b))
        assert _paths_between(g, cells, a, b) == expected
    on_paths = {c for a, b in legs for p in nx.all_shortest_paths(grid, a, b) for c in p}
    assert sorted(cells) == sorted(on_paths | {0, item, 71})
    k5 = 10 * robot + 5
    moves = {(cells[s], l, cells[t]) for s, l, t in g.transitions()}
    assert {(0, k5, start), (item - 10, k5, item), (item, k5, item + 10), (goal, k5, 71)} <= moves
    assert g.initial == 0 and cells[0] == 0 and [cells[m] for m in g.marked] == [71]


def test_golden_dot_draws_the_same_automaton():
    text = (CASES / "ROBOT1.dot").read_text()
    g = read_ads(CASES / "ROBOT1.ADS")
    assert text.count(" -> ") == g.num_transitions + 1  # + the initial arrow
    assert "doublecircle" in text and 'label="33\\n71"' in text


@pytest.fixture(scope="module")
def offline_dir(tmp_path_factory):
    named, warnings = build_automata(case_study(), budget=2_000_000)
    assert warnings == []
    out = tmp_path_factory.mktemp("offline")
    write_all({k: named[k] for k in ("PLANT", "SPEC", "SUPER")}, ["ads", "gen"], out)
    return out, named


def _quiet_faudes():
    with stdout_silenced():
        return require_module("faudes")


def test_libfaudes_supcon_of_the_ads_files_equals_ours(offline_dir):
    faudes = _quiet_faudes()
    out, named = offline_dir
    plant, spec, sup = (read_ads(out / f"{n}.ADS") for n in ("PLANT", "SPEC", "SUPER"))
    assert (plant.num_states, sup.num_states) == (21_250, 18_715)
    assert isomorph(sup, named["SUPER"])
    theirs = faudes.System()
    faudes.SupCon(to_faudes(faudes, plant), to_faudes(faudes, spec), theirs)
    assert theirs.Size() == 18_715
    assert faudes.LanguageEquality(theirs, to_faudes(faudes, sup))


def test_libfaudes_reads_our_gen_files(offline_dir):
    faudes = _quiet_faudes()
    out, named = offline_dir
    plant = faudes.System(str(out / "PLANT.gen"))
    spec = faudes.System(str(out / "SPEC.gen"))
    sup = faudes.System(str(out / "SUPER.gen"))
    assert (plant.Size(), plant.TransRelSize()) == (21_250, named["PLANT"].num_transitions)
    theirs = faudes.System()
    faudes.SupCon(plant, spec, theirs)
    assert faudes.LanguageEquality(theirs, sup)
