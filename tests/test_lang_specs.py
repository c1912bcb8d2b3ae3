"""Every spec in specs/ checks clean, formats idempotently and keeps its meaning."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import ROOT, run_cli

from lookahead_dsl.api import check, evaluate, format_text, load, load_text
from lookahead_dsl.automata import is_controllable, is_nonblocking, isomorph

SPECS = sorted((ROOT / "specs").glob("*.des"))
IDS = [s.stem for s in SPECS]


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


@pytest.mark.parametrize("spec", SPECS, ids=IDS)
def test_spec_checks_clean(spec, monkeypatch):
    monkeypatch.chdir(ROOT)
    model, diagnostics = check(_rel(spec))
    assert model is not None, [d.render() for d in diagnostics]
    assert not [d for d in diagnostics if d.severity == "error"]


def test_cli_check_passes_every_spec(monkeypatch):
    """`lookahead check` also builds the robot models: every spec still passes."""
    monkeypatch.chdir(ROOT)
    done = run_cli("check", *[_rel(s) for s in SPECS])
    assert done.returncode == 0, done.stderr
    assert done.stdout.count(": ok (") == len(SPECS)


@pytest.mark.parametrize("spec", SPECS, ids=IDS)
def test_fmt_round_trip(spec, monkeypatch):
    monkeypatch.chdir(ROOT)
    text = spec.read_text(encoding="utf-8")
    once = format_text(text, _rel(spec))
    assert format_text(once, _rel(spec)) == once
    assert load_text(once, _rel(spec)) == load_text(text, _rel(spec))
    assert once == text, f"{spec.name} is not formatted: run `lookahead fmt --write {_rel(spec)}`"


def test_fmt_keeps_every_comment():
    text = "robot 1 {   # one\n  start 7 # two\n# three\n  item 32 goal 70 }\n# four\n"
    out = format_text(text)
    for word in ("# one", "# two", "# three", "# four"):
        assert word in out
    assert format_text(out) == out


def test_fmt_check_exit_codes(tmp_path):
    messy = tmp_path / "messy.des"
    messy.write_text("lookahead   3\n", encoding="utf-8")
    assert run_cli("fmt", "--check", messy).returncode == 1
    assert run_cli("fmt", "--check", ROOT / "specs" / "small_factory.des").returncode == 0
    shown = run_cli("fmt", messy)
    assert shown.returncode == 0 and shown.stdout == "lookahead 3\n"
    assert run_cli("fmt", "--write", messy).returncode == 0
    assert messy.read_text(encoding="utf-8") == "lookahead 3\n"
    assert run_cli("fmt", "--check", messy).returncode == 0
    broken = tmp_path / "broken.des"
    broken.write_text("robot {\n", encoding="utf-8")
    result = run_cli("fmt", "--check", broken)
    assert result.returncode == 1 and "error[E001]" in result.stderr


def test_check_cli_summary_line():
    result = run_cli("check", "specs/paper_case_study.des", "specs/small_factory.des")
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        "specs/paper_case_study.des: ok (3 robots, 7x10 grid)",
        "specs/small_factory.des: ok (4 automata, 5 compositions)",
    ]


def test_case_study_layout():
    m = load(str(ROOT / "specs" / "paper_case_study.des"))
    w = m.warehouse
    assert (w.rows, w.cols, w.waiting, w.delivery_cell) == (7, 10, 0, 71)
    assert sorted(w.rack_cells) == [12, 13, 15, 16, 18, 19, 32, 33, 35, 36, 38, 39, 52, 53, 55, 56, 58, 59]
    assert all(r.entry == "north" for r in w.racks)
    assert [(r.id, r.tasks[0].start, r.tasks[0].item, r.tasks[0].goal) for r in m.robots] == [
        (1, 7, 32, 70),
        (2, 4, 18, 64),
        (3, 1, 38, 67),
    ]
    assert [m.scheme.label(1, d) for d in ("north", "east", "south", "west")] == [11, 13, 15, 17]
    assert len(m.mutex) == 1 and m.mutex[0].cells is None and m.mutex[0].robots is None
    assert (m.lookahead.n, m.lookahead.attitude, m.lookahead.reading) == (3, "optimistic", "window")


def test_remark2_adds_robot_4_to_the_case_study():
    base = load(str(ROOT / "specs" / "paper_case_study.des"))
    m = load(str(ROOT / "specs" / "paper_remark2.des"))
    assert m.warehouse == base.warehouse and m.lookahead == base.lookahead
    assert m.robots[:3] == base.robots
    assert m.robot(4).tasks[0].start == 10 and m.robot(4).tasks[0].item == 35 and m.robot(4).tasks[0].goal == 65


def test_small_factory_matches_tct(monkeypatch):
    from small_factory import small_factory

    built = evaluate(load(str(ROOT / "specs" / "small_factory.des")))
    spec, sup = built["SPEC"], built["SUPER"]
    assert (spec.num_states, spec.num_transitions) == (4, 22)
    assert (sup.num_states, sup.num_transitions) == (12, 24)
    assert is_controllable(built["FACT"], sup) and is_nonblocking(sup)
    reference = small_factory()
    for name in ("MACH1", "MACH2", "FACT", "SPEC", "SUPER"):
        assert isomorph(built[name], reference[name]), name


def test_evaluate_numbers_states_in_declaration_order():
    m = load_text("automaton A { events { 11 go 10 back } states x y z initial y marked x y -11-> z z -10-> x }")
    a = evaluate(m)["A"]
    assert a.state_labels == ("y", "x", "z") and a.initial == 0
    assert a.marked == frozenset({1})
    assert a.events[11].name == "go" and a.events[11].controllable and not a.events[10].controllable
    assert list(a.transitions()) == [(0, 11, 2), (2, 10, 1)]


def test_transfer_line_supervisor_is_proper():
    built = evaluate(load(str(ROOT / "specs" / "transfer_line.des")))
    sup = built["TLSUP"]
    assert is_controllable(built["TL"], sup) and is_nonblocking(sup)
    assert (sup.num_states, sup.num_transitions) == (
        built["TLSUP_TRIM"].num_states,
        built["TLSUP_TRIM"].num_transitions,
    )


def test_changes_spec_holds_every_kind_of_change():
    m = load(str(ROOT / "specs" / "warehouse_changes.des"))
    kinds = [(c.step, c.kind) for c in m.changes]
    assert kinds == sorted(kinds) and {k for _, k in kinds} == {"arrive", "fail", "block"}
    assert m.lookahead.path == "slack" and m.lookahead.slack == 2
    assert (m.lookahead.attitude, m.lookahead.guard) == ("optimistic", "rescue")
    assert m.host.address == "192.168.0.10" and m.robot(2).calibration.wheel_diameter == 43.2
    assert m.robot(1).calibration.drive_speed == 120.0 and m.robot(1).token == "robot-1-key"
    assert len(m.robot(2).tasks) == 2


def test_large_warehouse_has_a_dozen_robots():
    m = load(str(ROOT / "specs" / "warehouse_15x20.des"))
    assert len(m.robots) >= 12 and (m.warehouse.rows, m.warehouse.cols) == (15, 20)


def test_case_study_file_gives_the_hand_built_model():
    from dataclasses import replace

    from case_study import hand_built

    m = load(str(ROOT / "specs" / "paper_case_study.des"))
    hand = hand_built(n=3, attitude="optimistic", reading="window")
    assert m.warehouse.delivery_cell == hand.warehouse.delivery_cell
    same = replace(m, file=hand.file, mutex=(), warehouse=replace(m.warehouse, delivery=None))
    assert same == hand
