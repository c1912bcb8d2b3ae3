"""Blocking: detection with a reason, the banker's test, the blocking answers,
and the host's questions (concurrent moves)."""

from __future__ import annotations

import json
import random
import xml.etree.ElementTree as ET
from collections import Counter
from itertools import permutations

from conftest import run_cli

from lookahead_dsl import api
from lookahead_dsl.online import OnlineSupervisor, closed_loop, run_supervisor
from tests.case_study import case_study
from tests.pair_check import KernelPairs, shared_cell


def test_case_study_closed_loop_has_255_spurious_halts():
    sup = OnlineSupervisor(case_study())
    seen, halts = closed_loop(sup)
    assert len(halts) == 255
    for q in halts[:20]:
        d = sup.decide(q)
        assert d.reason and d.robots_involved
        assert sup.completion(q).possible  # a delivery is still possible: spurious
    # with rescue no reachable state halts
    rescued = OnlineSupervisor(case_study(), guard="rescue")
    _, none = closed_loop(rescued)
    assert none == []


def test_reason_names_robots_and_cell():
    sup = OnlineSupervisor(case_study())
    d = sup.decide(sup.state_at((26, 0, 11)))
    assert d.enabled == ()
    assert d.robots_involved == (1, 3)
    assert d.reason.startswith("robots 1 and 3:") and "cell 23" in d.reason


def test_banker_test_detects_a_true_deadlock():
    """Horizon runs leave the offline supervisor and deadlock; the guard never enters such a state."""
    model = case_study()
    dead = []
    for seed in range(40):
        sup = OnlineSupervisor(model, reading="horizon", choice="random", seed=seed)
        run = run_supervisor(sup)
        if run.outcome == "blocked":
            q = sup.state_at(run.final_state)
            if not sup.completion(q).possible:
                dead.append((sup, q))
    assert dead, "some random horizon run deadlocks on the case study"
    sup, q = dead[0]
    c = sup.completion(q)
    assert c.stuck and c.needs and "deadlock" in sup.decide(q).reason and "needs cell" in sup.decide(q).reason
    for seed in range(40):
        guarded = OnlineSupervisor(model, reading="horizon", guard="filter", choice="random", seed=seed)
        run = run_supervisor(guarded)
        state = guarded.initial_state()
        for step in run.steps:
            assert guarded.completion(state).possible
            if step.fired is not None:
                state = guarded.step(state, step.fired)


def test_completion_order_is_linear_and_replayable():
    sup = OnlineSupervisor(case_study())
    state = sup.state_at((22, 27, 26))
    c = sup.completion(state)
    assert c.possible and sorted(c.order) == [1, 2, 3]
    rid, lab = c.first_move
    assert sup.robot_of(lab) == rid == c.order[0]


def test_pair_safety_agrees_with_a_brute_force_check_on_the_kernel():
    """The one rule for concurrent moves (the host's), against the kernel's SUP(q)
    tried by brute force, on every ordered pair of enabled moves at the states of
    random walks, both readings; a safe pair never shares a cell the robots may
    not share."""
    seen = Counter()
    for reading in ("window", "horizon"):
        sup = OnlineSupervisor(case_study(), reading=reading)
        for seed in range(3):
            rng = random.Random(seed)
            state = sup.initial_state()
            for k in range(45):
                d = sup.decide(state)
                if not d.enabled:
                    break
                if k % 2 == 0:
                    kernel = KernelPairs(sup, d)
                    for a, b in permutations(d.enabled, 2):
                        ours = sup.pair_safe(d, a, b)
                        assert ours == kernel.safe(a, b), (reading, sup.cells(state), a, b)
                        assert not ours or shared_cell(sup, d, a, b) is None
                        seen[ours] += 1
                state = sup.step(state, rng.choice(d.enabled))
    assert seen[True] >= 20 and seen[False] >= 20, seen


def test_pair_safety_at_the_case_studys_start_cells():
    sup = OnlineSupervisor(case_study())
    d = sup.decide(sup.state_at((7, 4, 1)))
    assert sup.pair_safe(d, 15, 33)  # robot 1 south, robot 3 east: far apart
    assert not sup.pair_safe(d, 17, 33)  # 17 is disabled at q
    assert not sup.pair_safe(d, 15, 15)  # one robot


def test_grow_resolves_the_halt_at_26_0_11():
    sup = OnlineSupervisor(case_study(), grow=5)
    d = sup.decide(sup.state_at((26, 0, 11)))
    assert d.enabled and d.lookahead > 3 and "grown" in d.note


def test_replay_svg_and_html(tmp_path):
    trace = tmp_path / "t.json"
    assert (
        run_cli("run", "specs/paper_case_study.des", "--choice", "largest", "--trace", trace, "--no-timing").returncode
        == 1
    )
    svg = tmp_path / "run.svg"
    out = run_cli("render", "specs/paper_case_study.des", "--replay", trace, "-o", svg)
    assert out.returncode == 0, out.stderr
    root = ET.parse(svg).getroot()
    circles = [e for e in root.iter() if e.tag.endswith("circle")]
    assert len(circles) == 3
    disabled = [e for e in root.iter() if e.tag.endswith("title") and "disabled" in (e.text or "")]
    assert disabled  # the last step disables every move
    page = tmp_path / "run.html"
    assert run_cli("render", "specs/paper_case_study.des", "--replay", "-o", page).returncode == 0
    text = page.read_text()
    assert (
        text.startswith("<!DOCTYPE html>")
        and "<svg" in text
        and "http" not in text.replace("http://www.w3.org/2000/svg", "")
    )
    data = json.loads(trace.read_text())
    assert data["outcome"] == "blocked"
    assert api.render_replay(case_study(), api.robot_models(case_study()), data, "svg") == svg.read_bytes()
