"""The host's moves in flight under the ``local`` reading (host/local_moves.py),
without a network: on a crop of the MovingAI map, whatever order the ``done``
reports come back in, no two robots hold one cell (a moving robot holds both),
every robot is delivered, and replaying the records rebuilds the same fleet."""

from __future__ import annotations

import random
from dataclasses import replace

import pytest
from test_host_fleet_sim import DATA

from lookahead_dsl import api
from lookahead_dsl.host.fleet import Fleet
from lookahead_dsl.host.journal import Record
from lookahead_dsl.host.local_moves import LocalMoves
from lookahead_dsl.importers import Crop

LOCAL = dict(reading="local", decompose=False, choice="progress", guard="rescue")


@pytest.fixture(scope="module")
def crop_model():
    grid = api.read_movingai_map(str(DATA / "warehouse-10-20-10-2-1.map"))
    scen = str(DATA / "warehouse-10-20-10-2-1-random-1.scen")
    done = api.movingai_model(
        grid, api.read_movingai_scenario(scen, grid), crop=Crop(0, 0, 30, 20), scenario=scen, file="crop.des"
    )
    model = done.model
    return replace(model, lookahead=replace(model.lookahead, **LOCAL))


def held_cells_distinct(fleet: Fleet) -> None:
    cells = [fleet.cell(r) for r in fleet.state]
    for p in fleet.outstanding():
        cells.append(p.dst)  # its from is the cell it stands on
    cells = [c for c in cells if not fleet.exempt(c)]
    assert len(cells) == len(set(cells)), f"two robots hold one cell: {sorted(cells)}"


def run_in_random_order(fleet: Fleet, seed: int, records: list[Record]) -> int:
    rng = random.Random(seed)
    ready = set(fleet.slots)
    for rid in ready:
        fleet.wake(rid)
    most = 0
    for _ in range(5000):
        for p in fleet.propose(ready):
            records.append(p.record())
            fleet.issue(p)
        held_cells_distinct(fleet)
        most = max(most, len(fleet.moving))
        if fleet.outcome() is not None:
            break
        rid = rng.choice(sorted(fleet.moving))
        p = fleet.moving[rid]
        records.append(Record.make("done", robot=rid, seq=p.seq, cell=p.dst, event=p.event, count=fleet.fired + 1))
        fleet.apply_done(rid, p.seq)
    return most


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_local_reading_delivers_in_any_order_of_reports(crop_model, seed):
    fleet = Fleet(crop_model)
    assert isinstance(fleet.rule, LocalMoves)
    records: list[Record] = []
    most = run_in_random_order(fleet, seed, records)
    assert fleet.outcome() == "delivered", fleet.last_reason
    assert most >= 2
    again = Fleet(crop_model)
    for rec in records:
        assert again.replay(rec) is None
    assert again.state == fleet.state and again.fired == fleet.fired
    assert again.delivered()


def first_permits(fleet: Fleet) -> tuple[set[int], list]:
    """Every robot connected and the first permits issued: (robots ready, permits)."""
    ready = set(fleet.slots)
    for rid in ready:
        fleet.wake(rid)
    first = fleet.propose(ready)
    for p in first:
        fleet.issue(p)
    return ready, first


def test_a_busy_fault_lets_the_move_be_permitted_again(crop_model):
    fleet = Fleet(crop_model)
    ready, first = first_permits(fleet)
    p = first[0]
    assert fleet.apply_fault(p.robot, p.seq, "busy") == "retry"
    again = fleet.propose(ready)
    assert [q.event for q in again if q.robot == p.robot] == [p.event]
    held_cells_distinct(fleet)


@pytest.mark.parametrize("seed", [1, 2])
def test_the_plan_guard_delivers_in_any_order_of_reports_and_after_a_busy_fault(crop_model, seed):
    """``guard plan`` at the host: reports in random order, and a ``busy``
    fault while moves are under way (the rule is rebuilt, the moves under
    way planned from their targets); never two robots in one cell."""
    model = replace(crop_model, lookahead=replace(crop_model.lookahead, guard="plan"))
    fleet = Fleet(model)
    assert isinstance(fleet.rule, LocalMoves) and fleet.rule.d.plan is not None
    _, first = first_permits(fleet)
    assert len(first) >= 2
    p = first[0]
    before = fleet.rule.d.plan
    assert fleet.apply_fault(p.robot, p.seq, "busy") == "retry"
    assert len(fleet.moving) >= 1  # the rule is rebuilt with these under way
    records: list[Record] = []
    run_in_random_order(fleet, seed, records)
    assert fleet.rule.d.plan is not None and fleet.rule.d.plan is not before
    assert fleet.outcome() == "delivered", fleet.last_reason


@pytest.mark.parametrize("seed", [0, 3])
def test_the_plan_guard_resumes_mid_run_from_the_records(crop_model, seed):
    """``guard plan``: a fleet rebuilt from the records of a run cut off after
    40 reports, with moves under way (``--resume``), plans afresh from where
    the robots stand and delivers; never two robots in one cell."""
    model = replace(crop_model, lookahead=replace(crop_model.lookahead, guard="plan"))
    fleet = Fleet(model)
    ready, _ = first_permits(fleet)
    records = [p.record() for p in fleet.moving.values()]
    rng = random.Random(seed)
    for _ in range(40):
        rid = rng.choice(sorted(fleet.moving))
        p = fleet.moving[rid]
        records.append(Record.make("done", robot=rid, seq=p.seq, cell=p.dst, event=p.event, count=fleet.fired + 1))
        fleet.apply_done(rid, p.seq)
        for q in fleet.propose(ready):
            records.append(q.record())
            fleet.issue(q)
    again = Fleet(model)
    for rec in records:
        assert again.replay(rec) is None
    assert again.moving and any(not again.exempt(again.cell(r)) for r in again.state)  # robots on the grid
    run_in_random_order(again, seed, [])
    assert again.outcome() == "delivered", again.last_reason
