"""The host's decisions, without a network: whatever order the reports come back
in, no two robots are ever permitted into one cell, every robot is delivered,
and a log replay rebuilds the same fleet."""

from __future__ import annotations

import random
from dataclasses import replace

import pytest
from host_support import load_model
from hypothesis import given, settings
from hypothesis import strategies as st
from pair_check import KernelPairs, shared_cell

from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.host.fleet import Fleet
from lookahead_dsl.host.journal import Record
from lookahead_dsl.online.policy import ChoicePolicy
from lookahead_dsl.semantics.model import Change, Robot, Task
from lookahead_dsl.warehouse.robots import resume_model

SPEC = "specs/paper_case_study.des"


def case_study():
    return load_model(SPEC)


def held_ok(fleet: Fleet) -> None:
    """No two robots hold one cell; no robot moves into an obstacle (a robot may
    stand on one: a cell blocked under it, which it may only leave)."""
    cells = [fleet.cell(r) for r in fleet.state] + [p.dst for p in fleet.outstanding()]
    cells = [c for c in cells if not fleet.exempt(c)]
    assert len(cells) == len(set(cells)), f"two robots hold one cell: {cells}"
    assert not {p.dst for p in fleet.outstanding()} & set(fleet.sup.obstacles)


def done_record(fleet: Fleet, p) -> Record:
    """The log's record of permit ``p``'s done, as the server writes it."""
    return Record.make("done", robot=p.robot, seq=p.seq, cell=p.dst, event=p.event, count=fleet.fired + 1)


def drive(fleet: Fleet, rng: random.Random, ready=None, limit: int = 2000):
    """Complete outstanding moves in a random order; returns (outcome, records, most moving)."""
    records, most = [], 0
    for _ in range(limit):
        while fleet.change_ready():
            records.append(Record.make("change", count=fleet.fired))
            fleet.apply_changes()
        ids = set(fleet.state) if ready is None else ready(fleet)
        for p in fleet.propose(ids):
            records.append(p.record())
            fleet.issue(p)
            held_ok(fleet)
        most = max(most, len(fleet.outstanding()))
        outcome = fleet.outcome()
        if outcome:
            return outcome, records, most
        flying = fleet.outstanding()
        assert flying, "nothing under way and no outcome: the run is stranded"
        p = rng.choice(flying)
        assert fleet.check_done(p.robot, p.seq, p.dst) is None
        records.append(done_record(fleet, p))
        fleet.apply_done(p.robot, p.seq)
        held_ok(fleet)
    raise AssertionError("no outcome")


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10**6))
def test_any_report_order_delivers_the_case_study_safely(seed):
    fleet = Fleet(case_study())
    outcome, records, most = drive(fleet, random.Random(seed))
    assert outcome == "delivered"
    assert fleet.fired == 53
    assert most >= 2
    again = Fleet(case_study())
    for rec in records:
        assert again.replay(rec) is None, rec
    assert again.state == fleet.state and again.fired == fleet.fired


def test_moves_are_refused_into_a_cell_held_by_a_moving_robot():
    fleet = Fleet(case_study())
    first = fleet.propose({1, 2, 3})
    assert [p.event for p in first] == [15, 25, 35]  # all three leave waiting at once
    for p in first:
        fleet.issue(p)
    assert fleet.propose({1, 2, 3}) == []  # one permit outstanding per robot
    for p in first:
        fleet.apply_done(p.robot, p.seq)
    nxt = fleet.propose({1, 2, 3})
    targets = [p.dst for p in nxt]
    assert len(targets) == len(set(targets))
    assert not set(targets) & {7, 4, 1} - {p.src for p in nxt}


def test_concurrent_moves_pass_a_brute_force_pair_check():
    """Every move permitted while others are under way, checked against the kernel's
    SUP(q) by brute force (tests/pair_check.py), not by the rule propose() applies:
    whole runs with reports in 20 random orders (without the rule, 8 of their
    ~1,560 pairs fail)."""
    checked = 0
    for seed in range(20):
        fleet = Fleet(case_study())
        rng = random.Random(seed)
        while not fleet.outcome():
            q = fleet.global_state()
            moving = [p.event for p in fleet.outstanding()]
            new = fleet.propose(set(fleet.state))
            d = fleet.sup.decide(q)
            kernel = KernelPairs(fleet.sup, d)
            for p in new:
                for a in moving:
                    assert kernel.safe(a, p.event) and kernel.safe(p.event, a), (fleet.sup.cells(q), a, p.event)
                    assert shared_cell(fleet.sup, d, a, p.event) is None
                    checked += 1
                fleet.issue(p)
                moving.append(p.event)
            p = rng.choice(fleet.outstanding())
            fleet.apply_done(p.robot, p.seq)
        assert fleet.outcome() == "delivered"
    assert checked >= 1000


def test_reports_that_do_not_fit_are_named_and_change_nothing():
    fleet = Fleet(case_study())
    p = fleet.propose({1})[0]
    fleet.issue(p)
    assert "never issued" in fleet.check_ack(1, 5)
    assert fleet.check_ack(1, 1) is None
    fleet.apply_ack(1, 1)
    assert "duplicate" in fleet.check_ack(1, 1)
    assert "not the permit outstanding" in fleet.check_done(1, 2, 7)
    assert "the permit goes to 7" in fleet.check_done(1, 1, 8)
    assert fleet.check_done(1, 1, 7) is None
    fleet.apply_done(1, 1)
    assert "duplicate done" in fleet.check_done(1, 1, 7)
    assert fleet.fired == 1 and fleet.cell(1) == 7


def test_a_robot_that_loses_its_line_becomes_an_obstacle_and_the_rest_finish():
    fleet = Fleet(case_study())
    rng = random.Random(1)
    for step in range(200):
        for p in fleet.propose(set(fleet.state)):
            fleet.issue(p)
        p = fleet.slots[2].outstanding
        if step >= 6 and p is not None:
            break
        p = rng.choice(fleet.outstanding())
        fleet.apply_done(p.robot, p.seq)
    assert p is not None and p.robot == 2
    assert fleet.apply_fault(2, p.seq, "lost line") == "failed"
    assert {p.src, p.dst} - {0, 71} <= set(fleet.sup.obstacles)
    outcome, _, _ = drive(fleet, rng)
    assert outcome == "delivered"
    assert fleet.slots[2].status == "removed"
    assert all(fleet.state[r] in fleet.sup.robot_model(r).automaton.marked for r in fleet.state)


def cut_off(fleet: Fleet) -> list[int]:
    """Robots standing still whose remaining way meets an obstacle although
    their tasks could be replanned around the obstacles."""
    out = []
    for rid, s in fleet.state.items():
        if fleet.slots[rid].outstanding is not None:
            continue
        if not fleet.sup.guard.reach_cells(rid, s) & fleet.sup.obstacles:
            continue
        try:
            resume_model(
                fleet.model,
                fleet.model.robot(rid),
                fleet.sup.robot_model(rid),
                s,
                blocked=frozenset(fleet.sup.obstacles),
            )
        except DiagnosticError:
            continue  # no way around
        out.append(rid)
    return out


def test_the_others_are_replanned_around_a_removed_robot():
    """Fleet.remove: a robot standing still is replanned at once, a moving one
    when its move is done; the fleet then mostly delivers, and a log replay
    replans at the same records."""
    outcomes = []
    for seed in range(20):
        rng = random.Random(seed)
        fleet, victim = Fleet(case_study()), 1 + seed % 3
        records = step_randomly(fleet, rng, rng.randint(3, 25))
        cells = sorted(c for c in fleet.held_by(victim) if not fleet.exempt(c))
        fleet.remove(victim, cells)
        records.append(Record.make("remove", robot=victim, cells=cells))
        assert cut_off(fleet) == []
        while fleet.outcome() is None:
            records += step_randomly(fleet, rng, 1)
            held_ok(fleet)
            assert cut_off(fleet) == [], seed
        outcomes.append(fleet.outcome())
        again = Fleet(case_study())
        for rec in records:
            assert again.replay(rec) is None, rec
        assert again.state == fleet.state and again.sup.obstacles == fleet.sup.obstacles
    assert outcomes.count("delivered") >= 15, outcomes


def step_randomly(fleet: Fleet, rng: random.Random, count: int) -> list[Record]:
    """Permit what may go, then finish one move at random, ``count`` times."""
    records = []
    for _ in range(count):
        for p in fleet.propose(set(fleet.state)):
            fleet.issue(p)
            records.append(p.record())
        p = rng.choice(fleet.outstanding())
        records.append(done_record(fleet, p))
        fleet.apply_done(p.robot, p.seq)
    return records


def test_changes_during_a_run_robot_arrives_and_one_fails():
    robot4 = Robot(4, (Task(10, 35, 65),))
    model = replace(
        case_study(), changes=(Change(8, "arrive", robot=robot4), Change(20, "fail", robot_id=3, mode="obstacle"))
    )
    fleet = Fleet(model)
    assert fleet.slots[4].status == "waiting" and 4 not in fleet.state
    outcome, records, _ = drive(fleet, random.Random(5))
    assert fleet.slots[4].status == "active"
    assert fleet.slots[3].status == "removed"
    assert outcome in ("delivered", "blocked")
    assert sum(r.kind == "change" for r in records) >= 1
    if outcome == "delivered":
        assert fleet.state[4] in fleet.sup.robot_model(4).automaton.marked


def test_the_changes_spec_delivers_in_any_report_order_and_new_tasks_start_where_the_robot_is():
    """specs/warehouse_changes.des: robot 1 gets a task at step 30, whether it is
    still at work or already delivered; it never drives from its parking spot
    (cell 0) again, and nobody enters the cell blocked at step 50."""
    model = load_model("specs/warehouse_changes.des")
    for seed in range(6):
        fleet = Fleet(model)
        outcome, records, most = drive(fleet, random.Random(seed))
        assert outcome == "delivered", (seed, fleet.last_reason)
        permits = [r for r in records if r.kind == "permit"]
        from_parking = [r for r in permits if r["robot"] == 1 and r["from"] == 0]
        assert len(from_parking) == 1, from_parking  # only the very first move
        changes = [i for i, r in enumerate(records) if r.kind == "change"]
        assert not any(r.kind == "permit" and r["to"] == 54 for r in records[changes[-1] :])
        assert most >= 2


@pytest.mark.parametrize("name", ["smallest", "largest", "random", "progress"])
def test_the_host_orders_moves_as_the_run_chooses_them(name):
    """ChoicePolicy.order (the host) puts first what ChoicePolicy.choose (the run)
    picks; a random order is a seeded shuffle (not the run's draw), the same
    for the same seed."""
    left = {15: 4, 23: 9, 33: 9, 35: 1}.__getitem__
    for seed in range(20):
        enabled = [35, 15, 33, 23][: 1 + seed % 4]
        order = ChoicePolicy(name, seed).order(enabled, left)
        assert sorted(order) == sorted(enabled)
        if name == "random":
            assert order == ChoicePolicy(name, seed).order(enabled, left)
        else:
            assert order[0] == ChoicePolicy(name, seed).choose(enabled, left)
