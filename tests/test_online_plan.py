"""``guard plan`` (online/plan.py): the timed plan, its cell order, and runs with it.

- The plan, checked from its steps alone: each robot's steps chain along its
  model to delivery, and at no tick do two robots hold one cell (a robot holds
  its cell while it waits, both cells while it moves).
- The order run with random delays (moves start and end in random order, as
  real robots would): never two robots in one cell, and everyone delivered.
  The same check catches an order that lets a robot jump its cell's queue.
- Robots moving at once (run_parallel), one move at a time (the sequential
  supervisor) and the host (over loopback): delivered and safe on random crops.
"""

from __future__ import annotations

import asyncio
import random
from dataclasses import replace

import pytest
from fleet_crops import LINE, random_instance
from fleet_crops import replay as _replay

from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.online.parallel import run_parallel
from lookahead_dsl.online.plan import PlanError, PlanOrder, timed_plan

PLAN = replace(LINE, guard="plan")


def _instance(seed: int):
    model, rms = random_instance(seed, PLAN)
    sup = OnlineSupervisor(model, rms)
    models = {r: sup.robot_model(r) for r in sup.robot_ids}
    return sup, models


def _held(models, exempt, steps, start=None) -> dict[tuple[int, int], int]:
    """(cell, tick) -> robot, from the steps alone (``start``: robot -> state,
    default the initial states); fails on two robots in one cell."""
    out: dict[tuple[int, int], int] = {}

    def hold(c: int, t: int, r: int) -> None:
        assert out.setdefault((c, t), r) == r, f"tick {t}: robots {out[(c, t)]} and {r} in cell {c}"

    for r, ss in steps.items():
        cells = models[r].cells
        here, since = cells[start[r] if start else models[r].automaton.initial], 0
        for st in ss:
            a, b = cells[st.source], cells[st.target]
            assert a == here
            if a not in exempt:
                for t in range(since, st.tick + 1):
                    hold(a, t, r)
            if a not in exempt and b not in exempt:
                hold(b, st.tick, r)
                since = st.tick + 1
            else:
                since = st.tick
            here = b
    return out


@pytest.mark.parametrize("seed", range(6))
def test_the_plan_chains_to_delivery_and_never_puts_two_robots_in_one_cell(seed):
    sup, models = _instance(seed)
    steps = timed_plan(models, sup.mutex.exempt)
    for r, ss in steps.items():
        g = models[r].automaton
        s = g.initial
        for st in ss:
            assert st.source == s and g.delta[s][st.label] == st.target
            s = st.target
        assert s in g.marked
        ticks = [st.tick for st in ss]
        assert ticks == sorted(ticks)
    held = _held(models, sup.mutex.exempt, steps)
    assert len(held) >= sum(len(ss) for ss in steps.values()) // 2


def test_the_cell_check_above_can_fail():
    """Two robots planned alone (nothing held) meet in a cell."""
    sup, models = _instance(0)
    exempt = sup.mutex.exempt
    alone = {}
    for r in models:
        alone |= timed_plan({r: models[r]}, exempt)
    with pytest.raises(AssertionError, match="in cell"):
        _held(models, exempt, alone)


def _delayed_run(order: PlanOrder, models, exempt, rng: random.Random, queue_jump: bool = False) -> int:
    """Start and end moves in random order until everyone is delivered;
    checks the cells at every change; the moves made."""
    state = {r: models[r].automaton.initial for r in models}
    under_way: dict[int, tuple[int, int]] = {}  # robot -> (source, target)
    where: dict[int, set[int]] = {}  # cell -> robots in it

    def enter(r: int, c: int) -> None:
        if c not in exempt:
            where.setdefault(c, set()).add(r)
            assert len(where[c]) == 1, f"robots {sorted(where[c])} in cell {c}"

    for r, s in state.items():
        enter(r, models[r].cells[s])
    moves = 0
    while not all(state[r] in models[r].automaton.marked for r in models):
        ready = []
        for r in models:
            if r in under_way or state[r] in models[r].automaton.marked:
                continue
            label = order.next_move(r)
            if label is None:
                continue
            if order.may_start(r, label) or (queue_jump and rng.random() < 0.3):
                ready.append((r, label))
        assert ready or under_way, "no robot may move and none is moving"
        if ready and (not under_way or rng.random() < 0.5):
            r, label = rng.choice(ready)
            t = models[r].automaton.delta[state[r]][label]
            if not queue_jump:
                assert order.may_start(r, label)
            order.next[r] += 1  # what PlanOrder.started does, without its own bookkeeping when jumping
            c = order.plan.entered(r, order.next[r] - 1)
            if c is not None:
                order.head[c] += 1
                order.inside.setdefault(c, set()).add(r)
            enter(r, models[r].cells[t])
            under_way[r] = (state[r], t)
        else:
            r = rng.choice(sorted(under_way))
            s, t = under_way.pop(r)
            order.ended(r, s, t)
            a = models[r].cells[s]
            if a != models[r].cells[t] and a not in exempt:
                where[a].discard(r)
            state[r] = t
            moves += 1
    return moves


@pytest.mark.parametrize("seed", range(4))
def test_the_order_survives_random_delays(seed):
    sup, models = _instance(seed)
    exempt = sup.mutex.exempt
    order = PlanOrder(models, exempt, {r: models[r].automaton.initial for r in models})
    moves = _delayed_run(order, models, exempt, random.Random(seed))
    assert moves == sum(len(ss) for ss in order.steps.values())


@pytest.mark.parametrize("seed", range(4))
def test_the_delay_check_catches_a_robot_that_jumps_its_cells_queue(seed):
    sup, models = _instance(seed)
    exempt = sup.mutex.exempt
    order = PlanOrder(models, exempt, {r: models[r].automaton.initial for r in models})
    with pytest.raises(AssertionError, match="in cell"):
        _delayed_run(order, models, exempt, random.Random(seed), queue_jump=True)


@pytest.mark.parametrize("seed", range(6))
def test_robots_moving_at_once_with_the_plan_are_safe_deliver_and_keep_the_plans_makespan(seed):
    sup, models = _instance(seed)
    steps = timed_plan(models, sup.mutex.exempt)
    exempt = sup.mutex.exempt
    span = max(
        (
            st.tick + 1
            for r, ss in steps.items()
            for st in ss
            if models[r].cells[st.source] not in exempt and models[r].cells[st.target] not in exempt
        ),
        default=0,
    )
    run = run_parallel(sup, max_ticks=2000)
    assert run.outcome == "delivered"
    assert _replay(sup, run.trace, run.ticks) == len(run.trace.events)
    grid_ticks = [e.tick + 1 for e in run.trace.events if e.source not in exempt and e.target not in exempt]
    assert max(grid_ticks) <= span  # the order runs each move no later than planned


@pytest.mark.parametrize("seed", range(3))
def test_one_move_at_a_time_with_the_plan_delivers_and_is_safe(seed):
    sup, models = _instance(seed)
    exempt = sup.mutex.exempt
    state = sup.initial_state()
    for _ in range(10_000):
        if sup.delivered(state):
            break
        d = sup.decide(state)
        assert d.enabled, d.reason
        state = sup.step(state, d.enabled[0])
        cells = [c for c in sup.cells(state) if c not in exempt]
        assert len(cells) == len(set(cells))
    assert sup.delivered(state)


def test_robots_standing_in_each_others_only_ways_have_no_plan():
    """Two robots on the grid, each the other's goal cell on a one-cell corridor."""
    from lookahead_dsl.importers import Agent, Crop, movingai_model, parse_map
    from lookahead_dsl.warehouse import robot_models

    grid = parse_map("type octile\nheight 1\nwidth 4\nmap\n....\n", "line.map")
    agents = [Agent(1, 0, (0, 0), (3, 0), 0.0), Agent(2, 0, (3, 0), (0, 0), 0.0)]
    model = movingai_model(grid, agents, crop=Crop(0, 0, 3, 0), lookahead=PLAN).model
    sup = OnlineSupervisor(model, robot_models(model))
    models = {r: sup.robot_model(r) for r in sup.robot_ids}
    on_grid = {r.id: models[r.id].state_of(r.tasks[0].start) for r in model.robots}  # each on its start cell
    with pytest.raises(PlanError, match="each other"):
        timed_plan(models, sup.mutex.exempt, on_grid)
    d = sup.decide(tuple(on_grid[r] for r in sup.robot_ids))
    assert d.enabled == () and d.reason.startswith("no timed plan")


def test_the_host_delivers_a_simulated_fleet_with_the_plan(tmp_path):
    from fleet_log_check import check_log  # noqa: F401  (the serve_fleet check reads the log)
    from fleet_robots import serve_fleet
    from test_host_fleet_sim import imported

    from lookahead_dsl import api
    from lookahead_dsl.importers import Crop

    spec, _ = imported(tmp_path, Crop(0, 0, 30, 20))  # the importer's line has the plan guard
    model = api.load(str(spec))
    assert model.lookahead.guard == "plan"
    run = asyncio.run(serve_fleet(spec, model, tmp_path / "run.jsonl", move_s=0.01, heartbeat=1.0, timeout=300))
    assert run.summary.startswith("delivered:"), run.summary
    assert run.log.violations == [] and run.log.delivered == {r.id for r in model.robots}
    assert run.log.most_moving >= 2


def test_robots_on_the_grid_are_planned_in_rounds():
    """Robot 1 stands at 0 on its way to 5, robot 2 at 2 on its way to 4:
    robot 1 (more moves left) cannot get past robot 2 standing, so robot 2 is
    planned first and robot 1 in the next round; robot 3, outside and on its
    way from 1 to 0, is planned after both (before robot 1 is, robot 1's
    cell is in its way for good)."""
    from lookahead_dsl.importers import Agent, Crop, movingai_model, parse_map
    from lookahead_dsl.warehouse import robot_models

    grid = parse_map("type octile\nheight 1\nwidth 6\nmap\n......\n", "line.map")
    agents = [Agent(1, 0, (0, 0), (5, 0), 0.0), Agent(2, 0, (2, 0), (4, 0), 0.0), Agent(3, 0, (1, 0), (0, 0), 0.0)]
    model = movingai_model(grid, agents, crop=Crop(0, 0, 5, 0), lookahead=PLAN).model
    sup = OnlineSupervisor(model, robot_models(model))
    models = {r: sup.robot_model(r) for r in sup.robot_ids}
    start = {r.id: models[r.id].state_of(r.tasks[0].start) for r in model.robots[:2]}
    start[3] = models[3].automaton.initial  # in the waiting area
    steps = timed_plan(models, sup.mutex.exempt, start)
    cells = {r: models[r].cells for r in models}
    enters = {(r, cells[r][st.target]): st.tick for r, ss in steps.items() for st in ss}
    leaves = {(r, cells[r][st.source]): st.tick for r, ss in steps.items() for st in ss}
    at = Crop(0, 0, 5, 0).cell
    assert enters[(1, at((3, 0)))] > leaves[(2, at((2, 0)))]  # robot 1 passes (2, 0) after robot 2 has left it
    assert enters[(3, at((1, 0)))] > leaves[(1, at((1, 0)))]  # robot 3 enters after robot 1 has gone by
    _held(models, sup.mutex.exempt, steps, start)


def test_a_run_with_no_plan_ends_blocked_and_says_why():
    """The two robots of the corridor test above, started on the grid, robots moving at once."""
    from lookahead_dsl.importers import Agent, Crop, movingai_model, parse_map
    from lookahead_dsl.warehouse import robot_models

    grid = parse_map("type octile\nheight 1\nwidth 4\nmap\n....\n", "line.map")
    agents = [Agent(1, 0, (0, 0), (3, 0), 0.0), Agent(2, 0, (3, 0), (0, 0), 0.0)]
    model = movingai_model(grid, agents, crop=Crop(0, 0, 3, 0), lookahead=PLAN).model
    sup = OnlineSupervisor(model, robot_models(model))
    start = tuple(sup.robot_model(r.id).state_of(r.tasks[0].start) for r in model.robots)
    run = run_parallel(sup, start=start, max_ticks=100)
    assert run.outcome == "blocked" and run.trace.events == ()
    assert run.trace.end.reason.startswith("no timed plan: robots 1, 2 stand in each other's ways")


def test_the_plan_never_disables_an_uncontrollable_move(tmp_path):
    """South moves uncontrollable: every decision keeps the lookahead's
    enabled south moves, and a run that fires one off the plan (the next
    decision plans afresh) still delivers."""
    from conftest import ROOT

    from lookahead_dsl import api

    text = (ROOT / "specs" / "itemless.des").read_text(encoding="utf-8")
    text = text.replace(
        "mutex cells", "events { north 1  east 3  south 5 uncontrollable  west 7  multiplier 10 }\nmutex cells"
    )
    spec = tmp_path / "unc.des"
    spec.write_text(text, encoding="utf-8")
    model = api.load(str(spec))
    lookahead = OnlineSupervisor(model)
    sup = OnlineSupervisor(model, guard="plan")
    unc = sup.uncontrollable
    state, off_plan = sup.initial_state(), 0
    for _ in range(1000):
        if sup.delivered(state):
            break
        d = sup.decide(state)
        forced = [lab for lab in lookahead.decide(state).enabled if lab in unc]
        assert set(forced) <= set(d.enabled)
        planned = set(sup._plan.permitted(dict(zip(sup.robot_ids, state))).values()) if sup._plan else set()
        unplanned = [lab for lab in forced if lab not in planned]
        pick = unplanned[0] if unplanned and not off_plan else sorted(planned or forced)[0]
        off_plan += pick not in planned
        state = sup.step(state, pick)
    assert sup.delivered(state) and off_plan > 0
