"""``oneway`` lanes in the warehouse pictures (export/lanes.py).

The numbered picture puts the lane's arrow beside the number of exactly the
lane cells; the overview of the MovingAI map imported with ``--lanes`` has
one arrow per run of lane cells (counted here from the spec's lanes, runs
found independently), a legend line for them, and renders with Graphviz.
"""

from __future__ import annotations

import re
import shutil

import pytest
from conftest import IN_CI, ROOT, run_cli

from lookahead_dsl.api import load_text, robot_models
from lookahead_dsl.export.grid import grid_dot
from lookahead_dsl.importers import movingai_model, read_map, read_scenario

SPEC = """warehouse {
  grid 3 x 6
  oneway east 7..12
  oneway south 3 9
}
robot 1 { start 7  goal 12 }
robot 2 { start 12  goal 7 }
mutex cells except waiting delivery
"""


def test_the_numbered_picture_marks_the_lane_cells():
    model = load_text(SPEC, "lanes.des")
    dot = grid_dot(model, robot_models(model))
    marked = {int(m.group(1)): m.group(2) for m in re.finditer(r'POINT-SIZE="14">(\d+) ([^<]+)</FONT>', dot)}
    assert marked == {7: "→", 8: "→", 10: "→", 11: "→", 12: "→", 3: "↓", 9: "→↓"}


def _runs(cells: set[int], step: int, cols: int) -> int:
    """How many runs of consecutive cells along ``step`` (independent count)."""
    return sum(1 for c in cells if c - step not in cells or (step == 1 and (c - 1) % cols == 0))


def test_the_overview_draws_one_arrow_per_run_and_renders(tmp_path):
    data = ROOT / "benchmarks" / "data"
    grid = read_map(str(data / "warehouse-10-20-10-2-1.map"))
    model = movingai_model(
        grid, read_scenario(str(data / "warehouse-10-20-10-2-1-random-1.scen"), grid), lanes=True
    ).model
    w = model.warehouse
    dot = grid_dot(model, robot_models(model))
    expected = sum(
        _runs(set(lane.cells), 1 if lane.direction in ("east", "west") else w.cols, w.cols) for lane in w.lanes
    )
    arrows = re.findall(r'  lane\d+ \[shape="plaintext".*label="([←→↑↓])"', dot)
    assert len(arrows) == expected > 100
    assert set(arrows) == {"←", "→", "↑", "↓"}
    assert f"one-way lanes ({len(w.lanes)})" in dot
    if shutil.which("neato") is None:
        if IN_CI:
            pytest.fail("Graphviz (neato) is missing in CI")
        pytest.skip("Graphviz (neato) is not installed")
    spec = tmp_path / "w.des"
    from lookahead_dsl.importers import movingai_spec

    done = movingai_model(
        grid, read_scenario(str(data / "warehouse-10-20-10-2-1-random-1.scen"), grid), robots=50, lanes=True
    )
    spec.write_text(movingai_spec(done), encoding="utf-8")
    out = tmp_path / "grid.svg"
    r = run_cli("render", str(spec), "--grid", "-o", str(out), cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    svg = out.read_text(encoding="utf-8")
    assert sum(len(re.findall(f">{a}</text>", svg)) for a in "←→↑↓") == expected


def test_the_svg_replay_marks_the_lane_cells(tmp_path):
    from lookahead_dsl.cli import main

    spec = tmp_path / "lanes.des"
    spec.write_text(SPEC + "lookahead 3 optimistic window guard rescue\n", encoding="utf-8")
    run = tmp_path / "run.json"
    r = run_cli("run", str(spec), "--json", cwd=ROOT)
    assert r.returncode == 0, r.stderr
    run.write_text(r.stdout, encoding="utf-8")
    out = tmp_path / "replay.svg"
    assert main(["render", str(spec), "--replay", str(run), "-o", str(out)]) == 0
    marked = dict(re.findall(r">(\d+) ([←→↑↓]+)</text>", out.read_text(encoding="utf-8")))
    assert marked == {"7": "→", "8": "→", "10": "→", "11": "→", "12": "→", "3": "↓", "9": "→↓"}
