"""``lookahead import movingai --lanes``: corridors one cell wide as one-way lanes.

A golden spec of a crop of warehouse-10-20-10-2-1 with lanes, checked
against the map read without the package: every lane cell is a corridor
cell (obstacles or the crop's edge on both sides across it) and every
corridor cell is in a lane, row lanes alternate east/west from the top and
column lanes south/north from the left, the spec loads back as the model,
and the robot models keep to the lanes.  An agent the lanes cut off is an
import error; the lane finder's doctest runs.
"""

from __future__ import annotations

import doctest

import pytest
from conftest import ROOT, check_golden, run_cli
from test_movingai import CROP, MAP, SCEN

from lookahead_dsl.api import load, robot_models
from lookahead_dsl.importers import (
    Crop,
    ImportOptionError,
    movingai_model,
    movingai_spec,
    parse_map,
    parse_scenario,
    read_map,
    read_scenario,
)
from lookahead_dsl.importers import lanes as lanes_module

GOLDEN = ROOT / "tests" / "cases" / "import" / "warehouse_crop_lanes.des"
STEP = {"north": (-1, 0), "east": (0, 1), "south": (1, 0), "west": (0, -1)}


def _rows() -> list[str]:
    lines = MAP.read_text().splitlines()
    return lines[4:]


def _corridors(rows: list[str], crop: Crop) -> tuple[dict[int, set[int]], dict[int, set[int]]]:
    """Row corridor cells by y and column corridor cells by x, as crop cell numbers."""

    def free(x: int, y: int) -> bool:
        return crop.x0 <= x <= crop.x1 and crop.y0 <= y <= crop.y1 and rows[y][x] == "."

    def number(x: int, y: int) -> int:
        return (y - crop.y0) * crop.width + (x - crop.x0) + 1

    by_row: dict[int, set[int]] = {}
    by_col: dict[int, set[int]] = {}
    for y in range(crop.y0, crop.y1 + 1):
        for x in range(crop.x0, crop.x1 + 1):
            if not free(x, y):
                continue
            if not free(x, y - 1) and not free(x, y + 1):
                by_row.setdefault(y, set()).add(number(x, y))
            if not free(x - 1, y) and not free(x + 1, y):
                by_col.setdefault(x, set()).add(number(x, y))
    return by_row, by_col


def test_the_golden_crop_with_lanes_says_what_the_map_says(update_golden):
    grid = read_map(str(MAP))
    done = movingai_model(grid, read_scenario(str(SCEN), grid), robots=8, crop=CROP, scenario=str(SCEN), lanes=True)
    check_golden(GOLDEN, movingai_spec(done), update_golden)
    text = GOLDEN.read_text(encoding="utf-8")
    assert "--robots 8 --crop 20,10,70,30 --lanes" in text
    model = load(str(GOLDEN))
    assert model.warehouse == done.model.warehouse and model.robots == done.model.robots
    by_row, by_col = _corridors(_rows(), CROP)
    lanes = model.warehouse.lanes
    rows = [lane for lane in lanes if lane.direction in ("east", "west")]
    cols = [lane for lane in lanes if lane.direction in ("north", "south")]
    assert [lane.cells for lane in rows] == [frozenset(by_row[y]) for y in sorted(by_row)]
    assert [lane.cells for lane in cols] == [frozenset(by_col[x]) for x in sorted(by_col)]
    assert [lane.direction for lane in rows] == ["east", "west"] * (len(rows) // 2) + ["east"] * (len(rows) % 2)
    assert [lane.direction for lane in cols] == ["south", "north"] * (len(cols) // 2) + ["south"] * (len(cols) % 2)
    assert rows and cols
    against = {c: STEP[lane.direction] for lane in lanes for c in lane.cells}
    width, free = CROP.width, set(model.warehouse.free_cells())
    moves = 0
    for rm in robot_models(model):
        for q, out in enumerate(rm.automaton.delta):
            for t in out.values():
                a, b = rm.cells[q], rm.cells[t]
                if a in free and b in free:
                    (ra, ca), (rb, cb) = divmod(a - 1, width), divmod(b - 1, width)
                    for c in (a, b):
                        if c in against:
                            assert (rb - ra, cb - ca) != tuple(-x for x in against[c]), (a, b)
                    moves += 1
    assert moves > 0


def test_an_agent_the_lanes_cut_off_is_an_import_error():
    # row 0 east of (0, 0) is a corridor ending at (3, 0): its lane runs east, so (3, 0) cannot be left
    grid = parse_map("type octile\nheight 3\nwidth 4\nmap\n....\n.@@@\n....\n", "pocket.map")
    lines = "version 1\n0\tpocket.map\t4\t3\t0\t0\t0\t2\t2\n0\tpocket.map\t4\t3\t3\t0\t0\t2\t5\n"
    agents = parse_scenario(lines, "p.scen", grid)
    assert movingai_model(grid, agents).model.warehouse.lanes == ()
    assert movingai_model(grid, agents[:1], lanes=True).model.warehouse.lanes  # (0, 0) -> (0, 2) keeps to them
    with pytest.raises(ImportOptionError, match=r"cut the goal \(0, 2\) of scenario line 3 off"):
        movingai_model(grid, agents, lanes=True)


def test_the_lane_finder_doctest():
    result = doctest.testmod(lanes_module)
    assert result.attempted and not result.failed


def test_the_command_takes_lanes(tmp_path):
    out = tmp_path / "crop.des"
    args = ("--robots", "8", "--crop", "20,10,70,30", "--lanes", "-o", str(out))
    r = run_cli("import", "movingai", str(MAP), str(SCEN), *args, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    assert out.read_text(encoding="utf-8") == GOLDEN.read_text(encoding="utf-8")
