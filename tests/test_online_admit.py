"""``admit K``: at most K robots on the grid at once (online/admit.py).

Robots moving at once on random crops of the MovingAI warehouse, and the
sequential supervisor on the paper's case study: from the trace alone, at no
tick more than K robots are on the grid (a robot moving in counts from its
move's tick), every robot is delivered and no two robots share a cell.  The
same runs without the setting have more than K on the grid, so the count
can fail.  The language reads the option and refuses K below 1 (the golden
case tests/cases/check/admit_below_one).
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from fleet_crops import LINE
from fleet_crops import random_instance as _random_instance
from fleet_crops import replay as _replay

from lookahead_dsl.api import load, load_text
from lookahead_dsl.importers import lookahead_line
from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from lookahead_dsl.online.admit import Floor
from lookahead_dsl.online.parallel import run_parallel


def most_on_grid(sup: OnlineSupervisor, events) -> int:
    """The most robots on the grid at any tick, from a parallel run's events."""
    off = sup.mutex.exempt
    on: set[int] = set()
    most = 0
    for e in sorted(events, key=lambda e: e.tick):  # stable: a tick's instant moves first
        if e.target not in off:
            on.add(e.robot)
        elif e.source not in off:
            on.discard(e.robot)
        most = max(most, len(on))
    return most


@pytest.mark.parametrize("seed", range(3))
def test_parallel_runs_keep_at_most_k_robots_on_the_grid(seed):
    model, rms = _random_instance(seed, replace(LINE, admit=4))
    sup = OnlineSupervisor(model, rms)
    assert sup.settings.admit == 4
    run = run_parallel(sup, max_ticks=3000)
    assert run.outcome == "delivered"
    assert _replay(sup, run.trace, run.ticks) == len(run.trace.events)
    assert most_on_grid(sup, run.trace.events) == 4
    free = OnlineSupervisor(*_random_instance(seed))
    assert free.settings.admit is None
    assert most_on_grid(free, run_parallel(free, max_ticks=3000).trace.events) > 4


def _most_on_grid_in_turn(sup: OnlineSupervisor) -> tuple[str, int, bool]:
    """A sequential run's outcome, the most robots on the grid after any
    event, and whether a decision dropped a move in."""
    run = run_supervisor(sup)
    off = sup.mutex.exempt
    state, most, dropped = sup.initial_state(), 0, False
    for step in run.steps:
        dropped |= "robots are on the grid, dropped" in (step.note or "")
        if step.fired is not None:
            state = sup.step(state, step.fired)
        most = max(most, sum(1 for c in sup.cells(state) if c not in off))
    return run.outcome, most, dropped


@pytest.mark.parametrize("k", [1, 2])
def test_the_sequential_supervisor_drops_moves_in_while_the_grid_is_full(k):
    model = load("specs/paper_case_study.des")
    assert len(model.robots) == 3
    assert _most_on_grid_in_turn(OnlineSupervisor(model, choice="progress", admit=k)) == ("delivered", k, True)
    assert _most_on_grid_in_turn(OnlineSupervisor(model, choice="progress")) == ("delivered", 3, False)


def test_the_floor_asks_again_as_many_refused_robots_as_it_has_room_for():
    off = frozenset({0, 99})
    floor = Floor(2, off, {1: 5, 2: 6, 3: 0, 4: 0, 5: 0}, key=lambda r: -r)  # robot 5 first
    assert floor.full() and floor.admits(1, 5, 7)  # a grid move
    assert not floor.admits(3, 0, 8) and not floor.admits(5, 0, 9) and not floor.admits(4, 0, 10)
    assert not floor.admits(3, 0, 8)  # refused again: queued once
    assert floor.ended(1, 7) == set()  # a grid move: nobody left
    assert floor.ended(1, 99) == {5} and not floor.full()
    floor.started(5, 9)
    assert floor.full() and floor.vacancies() == set()
    assert floor.ended(2, 99) == {4}  # taken off the queue: asked again
    assert floor.ended(5, 99) == {3}  # room for two, one left in the queue
    assert floor.vacancies() == set() and Floor(None, off, {1: 5}).admits(2, 0, 7)


def test_the_lookahead_line_reads_admit_back():
    line = "lookahead 3 optimistic local choice progress guard rescue admit 7"
    spec = "warehouse { grid 2 x 3 }\nrobot 1 { start 1  goal 6 }\nmutex cells except waiting delivery\n"
    model = load_text(spec + line + "\n", "admit.des")
    assert model.lookahead.admit == 7 and "admit" in model.lookahead.written
    assert lookahead_line(model.lookahead) == line
    assert OnlineSupervisor(model).settings.summary()["admit"] == 7


def _answers(table, ids):
    return {r: table.allowed[r] for r in ids}, {c: (s.robots, s.size) for c, s in table.local.items()}


def test_a_hidden_robot_is_in_no_local_supervisor_and_shown_again_as_before():
    """LocalTable.hide leaves the table as if the robot were not in the fleet
    (compared with a table built without it); show brings back the table of
    a fresh reset."""
    from lookahead_dsl.online.local import LocalTable

    model, rms = _random_instance(1)
    sup = OnlineSupervisor(model, rms)
    start = sup.initial_state()
    table = sup.local_table()
    table.reset(start)
    full = _answers(table, sup.robot_ids)
    shared = [r for r in sup.robot_ids if any(r in s.robots for s in table.local.values())]
    assert shared, "no robot shares a local supervisor at the start"
    for rid in shared[:3]:
        affected = table.hide(rid)
        assert table.cells_of[rid] == frozenset() and not any(rid in s.robots for s in table.local.values())
        others = tuple(r for r in sup.robot_ids if r != rid)
        alone = LocalTable(others, table.caches, table.unc, table.mutex, table.obstacles, table.shapes, table.n)
        alone.reset(tuple(s for r, s in zip(sup.robot_ids, start) if r != rid))
        allowed, local = _answers(table, others)
        assert (allowed, local) == _answers(alone, others)
        assert {r for r in others if allowed[r] != full[0][r]} <= affected
        table.show(rid)
        assert _answers(table, sup.robot_ids) == full


def test_the_run_command_takes_admit():
    import json

    from conftest import ROOT, run_cli

    r = run_cli("run", "specs/paper_case_study.des", "--admit", "1", "--choice", "progress", "--json", cwd=ROOT)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["outcome"] == "delivered" and out["settings"]["admit"] == 1
    bad = run_cli("run", "specs/paper_case_study.des", "--admit", "0", cwd=ROOT)
    assert bad.returncode == 2 and "--admit" in bad.stderr and "Traceback" not in bad.stderr
