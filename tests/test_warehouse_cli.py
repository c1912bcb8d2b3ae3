"""``lookahead build``, ``synth`` and ``render`` on the case study.

The spec is given to the commands in-process (``api.load`` patched to the
hand-built model) so these tests do not depend on the parser; the
end-to-end run on ``specs/paper_case_study.des`` is in test_examples.py.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from conftest import require_tool

from lookahead_dsl import api
from lookahead_dsl.cli import main
from tests.case_study import case_study


@pytest.fixture(autouse=True)
def case_study_spec(monkeypatch):
    monkeypatch.setattr(api, "load", lambda path: case_study(), raising=False)


def test_synth_json(capsys):
    assert main(["synth", "case.des", "--json"]) == 0
    out = capsys.readouterr()
    data = json.loads(out.out)
    assert data["robots"] == {
        "1": {"states": 34, "transitions": 36},
        "2": {"states": 25, "transitions": 26},
        "3": {"states": 25, "transitions": 26},
    }
    assert data["plant"]["states"] == 21_250 and data["supervisor"]["states"] == 18_715
    assert set(data["spec"]) == {"states", "transitions"}
    assert set(data["seconds"]) >= {"plant", "spec", "supervisor"}
    assert out.err == ""


def test_synth_human_and_budget(capsys):
    assert main(["synth", "case.des", "--budget", "1000"]) == 0
    out = capsys.readouterr()
    assert "robot 1" in out.out and "skipped" in out.out
    assert "warning[W401]" in out.err
    assert main(["synth", "case.des", "--json", "--no-timing", "--budget", "1000"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["plant"] is None and "seconds" not in data and data["warnings"]


def test_bad_budget_is_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["synth", "case.des", "--budget", "zero"])
    assert exc.value.code == 2


def test_build_writes_every_file(tmp_path, capsys):
    assert main(["build", "case.des", "-o", str(tmp_path), "--format", "ads,dot,gen,json"]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    for n in ("ROBOT1", "ROBOT2", "ROBOT3", "PLANT", "SPEC", "SUPER"):
        assert {f"{n}.ADS", f"{n}.dot", f"{n}.gen", f"{n}.automaton.json", f"{n}.json"} <= names
    plant_map = json.loads((tmp_path / "PLANT.json").read_text())["states"]
    assert plant_map["0"] == [0, 0, 0] and len(plant_map) == 21_250
    data = json.loads((tmp_path / "ROBOT1.automaton.json").read_text())
    back = api.automaton_from_json((tmp_path / "ROBOT1.automaton.json").read_text())
    assert data["states"] == back.num_states == 34
    robot1 = api.robot_models(case_study())[0].automaton  # the JSON reads back as the model
    assert api.isomorph(back, robot1) and tuple(back.state_labels) == robot1.state_labels


def test_build_over_budget_writes_the_robots(tmp_path, capsys):
    assert main(["build", "case.des", "-o", str(tmp_path), "--budget", "100"]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "PLANT.ADS" not in names and "ROBOT3.ADS" in names and "ROBOT3.json" in names
    assert "W401" in capsys.readouterr().err


def test_build_unknown_format(tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["build", "case.des", "-o", str(tmp_path), "--format", "ads,xml"])
    assert exc.value.code == 2


def test_render_robot_and_grid(tmp_path):
    require_tool("dot")
    assert main(["render", "case.des", "robot2", "-o", str(tmp_path / "r2.svg")]) == 0
    ET.parse(tmp_path / "r2.svg")
    assert main(["render", "case.des", "--grid", "-o", str(tmp_path / "grid.png")]) == 0
    assert (tmp_path / "grid.png").read_bytes().startswith(b"\x89PNG")


def test_render_refuses_big_and_unknown(tmp_path, capsys):
    assert main(["render", "case.des", "SUPER", "-o", str(tmp_path / "s.svg")]) == 1
    assert "18,715 states" in capsys.readouterr().err
    assert main(["render", "case.des", "ROBOTT1", "-o", str(tmp_path / "x.svg")]) == 2
    assert "did you mean ROBOT1" in capsys.readouterr().err
    assert main(["render", "case.des", "ROBOT1", "-o", str(tmp_path / "x.gif")]) == 2


def test_render_grid_for_some_robots(tmp_path, capsys):
    require_tool("neato")
    import xml.etree.ElementTree as ET

    def texts(name):
        root = ET.parse(tmp_path / name).getroot()
        return {t.text for t in root.iter("{http://www.w3.org/2000/svg}text")}

    assert main(["render", "case.des", "--grid", "--robots", "1", "-o", str(tmp_path / "fig4.svg")]) == 0
    assert "S1" in texts("fig4.svg") and "S2" not in texts("fig4.svg")
    assert main(["render", "case.des", "--grid", "--robots", "none", "-o", str(tmp_path / "fig3.svg")]) == 0
    assert not {"S1", "S2", "S3"} & texts("fig3.svg") and "70" in texts("fig3.svg")
    assert main(["render", "case.des", "--grid", "--robots", "5", "-o", str(tmp_path / "x.svg")]) == 2
    assert "robots are 1, 2, 3" in capsys.readouterr().err
