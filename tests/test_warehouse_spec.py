"""The real spec files through the real commands (parser included)."""

from __future__ import annotations

import json

from conftest import ROOT, run_cli

from lookahead_dsl import api
from tests.case_study import hand_built

CASE = ROOT / "specs" / "paper_case_study.des"


def test_the_spec_file_is_the_hand_built_case_study():
    model, mine = api.load(str(CASE)), hand_built()
    assert (model.warehouse.rows, model.warehouse.cols) == (7, 10)
    assert model.warehouse.rack_cells == mine.warehouse.rack_cells
    assert [(r.id, r.tasks) for r in model.robots] == [(r.id, r.tasks) for r in mine.robots]
    robots = api.robot_models(model)
    assert [rm.cells for rm in robots] == [rm.cells for rm in api.robot_models(mine)]


def test_synth_json_on_the_spec_file():
    done = run_cli("synth", CASE, "--json", "--no-timing")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert [data["robots"][k]["states"] for k in "123"] == [34, 25, 25]
    assert data["plant"]["states"] == 21_250 and data["supervisor"]["states"] == 18_715
    assert "seconds" not in data


def test_build_generic_spec(tmp_path):
    done = run_cli("build", ROOT / "specs" / "small_factory.des", "-o", tmp_path, "--format", "ads")
    assert done.returncode == 0, done.stderr
    sup = api.read_ads(tmp_path / "SUPER.ADS")
    fact = api.read_ads(tmp_path / "FACT.ADS")
    assert api.is_controllable(fact, sup) and api.is_nonblocking(sup)
    names = json.loads((tmp_path / "MACH1.json").read_text())["states"]
    assert sorted(names.values()) == sorted(["idle", "working", "down"])


def test_render_of_an_unknown_file_is_a_diagnostic(tmp_path):
    done = run_cli("render", tmp_path / "missing.des", "--grid", "-o", tmp_path / "g.svg")
    assert done.returncode != 0 and "Traceback" not in done.stderr


def test_synth_and_build_agree_on_a_generic_spec(tmp_path):
    spec = ROOT / "specs" / "small_factory.des"
    done = run_cli("synth", spec, "--json")
    assert done.returncode == 0, done.stderr
    sizes = json.loads(done.stdout)["automata"]
    assert run_cli("build", spec, "-o", tmp_path).returncode == 0
    for name, size in sizes.items():
        g = api.read_ads(tmp_path / f"{name}.ADS")
        assert (size["states"], size["transitions"]) == (g.num_states, g.num_transitions), name
    assert {"FACT", "SPEC", "SUPER"} <= set(sizes) and "robots" not in json.loads(done.stdout)
