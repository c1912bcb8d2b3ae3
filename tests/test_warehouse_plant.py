"""Plant, mutex spec and offline supervisor: the paper's 21,250 and 18,715."""

from __future__ import annotations

import pytest

from lookahead_dsl.automata import is_controllable, is_nonblocking, truncate
from lookahead_dsl.semantics.model import Model, Mutex
from lookahead_dsl.warehouse.plant import (
    compile_warehouse,
    mutex_spec,
    plant_cells,
    plant_of,
    state_cells,
)
from lookahead_dsl.warehouse.robots import robot_models
from tests.case_study import case_study


@pytest.fixture(scope="module")
def compiled():
    return compile_warehouse(case_study())


def test_paper_sizes(compiled):
    assert compiled.plant.num_states == 34 * 25 * 25 == 21_250
    assert compiled.supervisor.num_states == 18_715
    assert compiled.diagnostics == []


def test_spec_is_the_collision_free_reachable_plant(compiled):
    plant, spec, robots = compiled.plant, compiled.spec, compiled.robots
    cells = plant_cells(plant, robots)

    def collides(t):
        grid = [c for c in t if 1 <= c <= 70]
        return len(grid) != len(set(grid))

    spec_cells = state_cells(compiled)["SPEC"]
    assert not any(collides(t) for t in spec_cells)
    assert spec.marked == frozenset(range(spec.num_states))
    # closed under every plant move between collision-free states
    by_label = {lab: i for i, lab in enumerate(plant.state_labels)}
    for s, lab in enumerate(spec.state_labels):
        p = by_label[lab]
        allowed = {e for e, d in plant.delta[p].items() if not collides(cells[d])}
        assert set(spec.delta[s]) == allowed
    free = sum(not collides(t) for t in cells)
    assert spec.num_states <= free


def test_supervisor_is_controllable_and_nonblocking(compiled):
    sup = compiled.supervisor
    assert is_controllable(compiled.plant, sup)
    assert is_nonblocking(sup)
    grid = [[c for c in t if 1 <= c <= 70] for t in state_cells(compiled)["SUPER"]]
    assert all(len(g) == len(set(g)) for g in grid)


@pytest.mark.parametrize("cells,sizes", [((7, 4, 1), [7, 4, 7]), ((22, 27, 26), [4, 8, 4])])
def test_paper_truncations(cells, sizes):
    robots = robot_models(case_study())
    got = [truncate(rm.automaton, rm.state_of(c), 3).automaton.num_states for rm, c in zip(robots, cells)]
    assert got == sizes


def test_over_budget_is_a_warning():
    out = compile_warehouse(case_study(), budget=20_000)
    assert out.plant is None and out.supervisor is None
    (d,) = out.diagnostics
    assert d.severity == "warning" and d.code == "W401" and "20,000" in d.message
    assert [rm.automaton.num_states for rm in out.robots] == [34, 25, 25]


def _with_mutex(*rules) -> Model:
    m = case_study()
    return Model(m.file, warehouse=m.warehouse, robots=m.robots, mutex=tuple(rules))


def test_mutex_rules_narrow_the_spec():
    base = compile_warehouse(case_study())
    only_12 = compile_warehouse(_with_mutex(Mutex(robots=frozenset({1, 2}))))
    some_cells = compile_warehouse(_with_mutex(Mutex(cells=frozenset({4, 5, 6, 7}))))
    none_shared = base.spec.num_states
    assert none_shared < only_12.spec.num_states < base.plant.num_states
    assert none_shared < some_cells.spec.num_states < base.plant.num_states
    # robots 2 and 3 may now share cells 26 and 27
    assert any(t[1] == t[2] == 26 for t in state_cells(only_12)["SPEC"])


def test_mutex_on_the_waiting_area_empties_the_spec():
    out = compile_warehouse(_with_mutex(Mutex(cells=frozenset({0}))))
    assert out.spec.is_empty() and out.supervisor.is_empty()


def test_plant_and_spec_functions_agree_with_a_search(compiled):
    """plant_of and mutex_spec on their own: K holds exactly the plant states
    a breadth-first search reaches through collision-free states."""
    robots = robot_models(case_study())
    plant = plant_of(robots)
    spec = mutex_spec(case_study(), plant, robots)
    cells = plant_cells(plant, robots)
    free = [len(g) == len(set(g)) for g in ([c for c in t if 1 <= c <= 70] for t in cells)]
    seen, todo = {plant.initial}, [plant.initial]
    while todo:
        for nxt in plant.delta[todo.pop()].values():
            if free[nxt] and nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    assert plant.num_states == 21_250
    assert sorted(spec.state_labels) == sorted(plant.label_of(s) for s in seen)
