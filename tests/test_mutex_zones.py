"""Zone capacity (``mutex NAME zone CELLS capacity K``) against a brute-force
count of robots per zone: over every reachable state of small plants (the
spec K), over every step of online runs (plain, decomposed, guarded) and of
host runs (where a robot counts at its cell and at the target of its permit).
A per-cell rule is the zone mechanism with one-cell zones of capacity 1, so
writing the cells as zones gives the very same spec.

The instances come from the tests' own generator, seeded by the case number.
"""

from __future__ import annotations

import random
from collections import deque
from dataclasses import replace

from lookahead_dsl import api
from lookahead_dsl.host.fleet import Fleet
from lookahead_dsl.online import OnlineSupervisor, reference_step, run_supervisor
from lookahead_dsl.semantics.check import check_text
from lookahead_dsl.semantics.model import Mutex
from lookahead_dsl.syntax.formatter import format_text
from lookahead_dsl.warehouse.instances import first_model
from lookahead_dsl.warehouse.plant import mutex_spec, plant_cells, plant_of

ZONE_SPEC = """\
warehouse { grid 7 x 10  storage 32 38 }
robot 1 { start 7  item 32  goal 70 }
robot 2 { start 4  item 38  goal 64 }
mutex cells except waiting delivery
mutex aisle zone 21..30 capacity 1 robots 1 2
"""


def zoned(seed: int, robots: int = 3):
    """A random warehouse whose middle rows form one zone of capacity 1 or 2,
    with or without the per-cell rule beside it."""
    rng = random.Random(seed)
    model, rms = first_model(rng, robots, rng.randint(5, 6), rng.randint(4, 6))
    w = model.warehouse
    band = frozenset(range(w.cols + 1, 3 * w.cols + 1))  # rows 2 and 3
    zone = Mutex(band, None, "band", capacity=rng.choice([1, 2]), zone=True)
    rules = (Mutex(), zone) if rng.random() < 0.7 else (zone,)
    return replace(model, mutex=rules), rms, zone, rules[0].zone is False


def breaks(cells, zone: Mutex, per_cell: bool, grid_size: int) -> bool:
    """The brute-force count: more robots in the zone than it holds, or two in
    one grid cell under the per-cell rule."""
    if sum(c in zone.cells for c in cells) > zone.capacity:
        return True
    on_grid = [c for c in cells if 1 <= c <= grid_size]
    return per_cell and len(on_grid) != len(set(on_grid))


def test_the_rule_reads_and_formats():
    model = api.load_text(ZONE_SPEC)
    assert format_text(ZONE_SPEC) == ZONE_SPEC
    assert model.mutex[0] == Mutex()
    assert model.mutex[1] == Mutex(frozenset(range(21, 31)), frozenset({1, 2}), "aisle", capacity=1, zone=True)
    wide = api.load_text(ZONE_SPEC.replace("21..30 capacity 1", "except waiting delivery capacity 2"))
    assert wide.mutex[1] == Mutex(None, frozenset({1, 2}), "aisle", capacity=2, zone=True)


def test_a_zone_holds_at_least_one_robot():
    model, diagnostics = check_text(ZONE_SPEC.replace("capacity 1", "capacity 0"))
    assert model is None
    assert [(d.code, d.message, d.span.line, d.span.col) for d in diagnostics] == [
        ("E113", "a zone's capacity must be at least 1, not 0", 5, 34)
    ]
    assert diagnostics[0].hint


def test_spec_is_the_brute_force_reachable_part():
    bites = 0
    for seed in range(40):
        model, rms, zone, per_cell = zoned(seed)
        plant = plant_of(rms, budget=None)
        spec = mutex_spec(model, plant, rms)
        w = model.warehouse
        cells = plant_cells(plant, rms)
        ok = [not breaks(c, zone, per_cell, w.rows * w.cols) for c in cells]
        want = set()
        if ok[plant.initial]:
            todo = deque([plant.initial])
            want.add(plant.initial)
            while todo:
                s = todo.popleft()
                for t in plant.delta[s].values():
                    if ok[t] and t not in want:
                        want.add(t)
                        todo.append(t)
        index = {label: s for s, label in enumerate(plant.state_labels)}
        got = {index[label] for label in spec.state_labels}
        assert got == want, seed
        bites += len(want) < sum(ok) or not all(ok)
    assert bites >= 30  # the zone removes states in most cases


def test_cells_rule_is_zones_of_one_cell():
    for seed in range(10):
        model, rms, _, _ = zoned(seed)
        w = model.warehouse
        per_cell = replace(model, mutex=(Mutex(),))
        as_zones = replace(
            model, mutex=tuple(Mutex(frozenset({c}), capacity=1, zone=True) for c in range(1, w.rows * w.cols + 1))
        )
        plant = plant_of(rms, budget=None)
        a, b = mutex_spec(per_cell, plant, rms), mutex_spec(as_zones, plant, rms)
        assert (a.delta, a.state_labels) == (b.delta, b.state_labels)


def test_online_runs_keep_every_zone():
    unguarded = 0
    for seed in range(60):
        model, rms, zone, per_cell = zoned(seed)
        rng = random.Random(seed)
        settings = dict(
            n=rng.choice([1, 2, 3]),
            attitude=rng.choice(["optimistic", "conservative"]),
            reading=rng.choice(["window", "horizon"]),
            decompose=rng.random() < 0.5,
            guard=rng.choice(["off", "filter", "rescue"]),
            choice="random",
            seed=seed,
        )
        size = model.warehouse.rows * model.warehouse.cols
        run = run_supervisor(OnlineSupervisor(model, rms, **settings))
        for step in run.steps:
            assert not breaks(step.state, zone, per_cell, size), (seed, step.state)
        assert not breaks(run.final_state, zone, per_cell, size)
        free = run_supervisor(OnlineSupervisor(replace(model, mutex=(Mutex(),)), rms, **settings))
        unguarded += any(breaks(s.state, zone, False, size) for s in free.steps)
    assert unguarded >= 10  # without the zone rule the same runs break it


def test_decomposition_agrees_with_the_whole_product():
    compared = split = 0
    for seed in range(30):
        model, rms, _, _ = zoned(seed, robots=3)
        rng = random.Random(seed)
        deco = OnlineSupervisor(model, rms, n=2, decompose=True, choice="random", seed=seed)
        mono = OnlineSupervisor(model, rms, n=2, factor=False)
        state = deco.initial_state()
        for _ in range(40):
            d = deco.decide(state)
            if d.delivered or not d.enabled:
                break
            m = mono.decide(state)
            if all(size > 0 for size in d.group_supervisor_states):
                assert m.enabled == d.enabled, (seed, deco.cells(state))
                compared += 1
                split += len(d.groups) > 1
            state = deco.step(state, rng.choice(d.enabled))
    assert compared > 200 and split > 20


def test_the_product_agrees_with_the_kernel_on_zones():
    """The online product (a robot's move checked against the zones) against
    truncate + sync + supcon with K the states whose zones hold no more than
    their capacity (every robot checked at once)."""
    compared = 0
    for seed in range(50):
        model, rms, _, _ = zoned(seed, robots=3)
        rng = random.Random(seed)
        n, reading = rng.choice([1, 2, 3]), rng.choice(["window", "horizon"])
        attitude = rng.choice(["optimistic", "conservative"])
        sup = OnlineSupervisor(model, rms, n=n, reading=reading, attitude=attitude, factor=False)
        state = sup.initial_state()
        for _ in range(10):
            d = sup.decide(state)
            ref = reference_step(rms, state, n, reading, attitude, sup.mutex)
            assert (d.supervisor_states, d.enabled) == (ref.supervisor_states, ref.enabled), (seed, state)
            compared += 1
            if not d.enabled:
                break
            state = sup.step(state, rng.choice(d.enabled))
    assert compared > 120


def holding(fleet: Fleet, zone: Mutex) -> int:
    """Robots that stand in the zone or hold a permit into it."""
    inside = {r for r in fleet.state if fleet.cell(r) in zone.cells}
    inside |= {p.robot for p in fleet.outstanding() if p.dst in zone.cells}
    return len(inside)


def test_host_counts_a_move_from_its_permit_to_its_done():
    delivered = 0
    for seed in range(25):
        model, _, zone, _ = zoned(seed)
        fleet = Fleet(model)
        rng = random.Random(seed)
        for _ in range(3000):
            for p in fleet.propose(set(fleet.state)):
                fleet.issue(p)
                assert holding(fleet, zone) <= zone.capacity, seed
            outcome = fleet.outcome()
            if outcome:
                delivered += outcome == "delivered"
                break
            flying = fleet.outstanding()
            assert flying, "stranded"
            p = rng.choice(flying)
            fleet.apply_done(p.robot, p.seq)
            assert holding(fleet, zone) <= zone.capacity, seed
    assert delivered >= 15


def test_a_halt_before_a_full_zone_says_so():
    model, rms, zone, _ = zoned(1)
    run = run_supervisor(OnlineSupervisor(model, rms, n=2))
    assert run.outcome == "blocked"
    assert (
        "every way to reach the ends of their 2-step windows puts more robots in a zone than it holds "
        "(entering cells 7, 8, 10)"
    ) in run.reason
    assert {7, 8, 10} <= zone.cells  # the cells named are the zone's


def test_the_local_reading_refuses_a_zone_rule(tmp_path):
    """In the spec: E402 (tests/cases/check/local_reading_zone.des); chosen on
    the command line: a usage error naming the readings that hold zones."""
    from conftest import run_cli

    spec = tmp_path / "zone.des"
    spec.write_text(
        "warehouse { grid 3 x 4 }\nrobot 1 { start 1  goal 12 }\nrobot 2 { start 4  goal 9 }\n"
        "mutex cells except waiting delivery\nmutex aisle zone 5..8 capacity 1\nlookahead 3 optimistic window\n"
    )
    assert run_cli("run", str(spec)).returncode == 0
    done = run_cli("run", str(spec), "--reading", "local")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "use the window or horizon reading" in done.stderr


def test_w009_exactly_when_the_zone_removes_no_state():
    """W009 says a zone never holds a robot back: the spec K with the zone is
    then the spec without it, and a zone one below the count does bite."""
    from lookahead_dsl.warehouse.robots import robot_models

    base = ZONE_SPEC.replace("mutex aisle zone 21..30 capacity 1 robots 1 2\n", "")
    checked = 0
    for zone, warned in (
        ("zone 21..30 capacity 2 robots 1 2", True),
        ("zone 21..30 capacity 3", True),
        ("zone 21..30 capacity 1 robots 1 2", False),
        ("zone 21..30 capacity 1", False),
    ):
        text = base + f"mutex aisle {zone}\n"
        model, diagnostics = check_text(text)
        codes = [d.code for d in diagnostics]
        assert model is not None, diagnostics
        assert ("W009" in codes) == warned, (zone, codes)
        rms = robot_models(model)
        plant = plant_of(rms, budget=None)
        without = replace(model, mutex=model.mutex[:1])
        a, b = mutex_spec(model, plant, rms), mutex_spec(without, plant, rms)
        assert ((a.delta, a.state_labels) == (b.delta, b.state_labels)) == warned, zone
        checked += 1
    assert checked == 4
