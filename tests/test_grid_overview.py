"""`render --grid` on the 161 x 63 MovingAI warehouse with 1,000 robots: no
numbered cells, no text over text or over the grid, every start and goal
mark on its robot's cell, the shades counting the robots' paths."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import pytest
from conftest import ROOT, require_tool

from lookahead_dsl import api
from lookahead_dsl.export.grid import PITCH, grid_dot
from lookahead_dsl.export.grid_overview import ShadeScale, cell_pitch, path_load, text_width

SVG = "{http://www.w3.org/2000/svg}"
DATA = ROOT / "benchmarks" / "data"


@pytest.fixture(scope="module")
def fleet():
    done = api.import_movingai(
        str(DATA / "warehouse-10-20-10-2-1.map"), str(DATA / "warehouse-10-20-10-2-1-random-1.scen")
    )
    return done.model, api.robot_models(done.model)


@pytest.fixture(scope="module")
def svg(fleet):
    require_tool("neato")
    model, robots = fleet
    return ET.fromstring(api.render_grid(model, robots, "svg"))


def _nodes(root) -> dict[str, ET.Element]:
    return {g.find(f"{SVG}title").text: g for g in root.iter(f"{SVG}g") if g.get("class") == "node"}


def text_boxes(root) -> list[tuple[str, float, float, float, float]]:
    """(text, left, top, right, bottom) of every text, from its anchor, font
    size and length (Helvetica is about 0.6 em wide a character)."""
    boxes = []
    for t in root.iter(f"{SVG}text"):
        if not t.text or not t.text.strip():
            continue
        x, y, size = float(t.get("x")), float(t.get("y")), float(t.get("font-size"))
        width = text_width(t.text, size)
        left = {"middle": x - width / 2, "end": x - width}.get(t.get("text-anchor"), x)
        boxes.append((t.text, left, y - 0.8 * size, left + width, y + 0.2 * size))
    return boxes


def overlaps(boxes) -> list[tuple[str, str]]:
    """Pairs of texts whose boxes overlap."""
    out = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            if a[1] < b[3] and b[1] < a[3] and a[2] < b[4] and b[2] < a[4]:
                out.append((a[0], b[0]))
    return out


def _polygon_box(g) -> tuple[float, float, float, float]:
    xs, ys = [], []
    for shape in g.iter():
        if shape.tag == f"{SVG}polygon":
            for point in shape.get("points").split():
                x, y = point.split(",")
                xs.append(float(x))
                ys.append(float(y))
    return min(xs), min(ys), max(xs), max(ys)


def test_the_overlap_check_has_teeth():
    root = ET.fromstring(
        '<svg xmlns="http://www.w3.org/2000/svg"><text x="10" y="20" font-size="11">8051</text>'
        '<text x="30" y="24" font-size="11" text-anchor="middle">+150</text>'
        '<text x="90" y="24" font-size="11">far</text></svg>'
    )
    assert overlaps(text_boxes(root)) == [("8051", "+150")]


def test_no_text_overlaps_another_or_the_grid(svg, fleet):
    model, _ = fleet
    boxes = text_boxes(svg)
    assert len(boxes) < 80, "per-cell text is back"
    assert not overlaps(boxes)
    nodes = _nodes(svg)
    runs = [_polygon_box(g) for name, g in nodes.items() if re.fullmatch(r"r\d+", name)]
    grid = (min(r[0] for r in runs), min(r[1] for r in runs), max(r[2] for r in runs), max(r[3] for r in runs))
    inside = [b[0] for b in boxes if b[1] < grid[2] and grid[0] < b[3] and b[2] < grid[3] and grid[1] < b[4]]
    assert inside == []
    width, height = grid[2] - grid[0], grid[3] - grid[1]
    pitch = cell_pitch(model.warehouse)
    assert abs(width - 161 * pitch) < 1 and abs(height - 63 * pitch) < 1 and pitch < PITCH / 4


def test_no_cell_numbers_only_the_margins(svg):
    nodes = _nodes(svg)
    texted = {name for name, g in nodes.items() if any(t.text for t in g.iter(f"{SVG}text"))}
    assert all(re.fullmatch(r"row\d+|col\d+|legend|waiting|delivery", n) for n in texted), texted
    rows = sorted(int(n[3:]) for n in texted if n.startswith("row"))
    assert rows == list(range(0, 63, 5))
    assert [t.text for t in nodes["row35"].iter(f"{SVG}text")] == [str(35 * 161 + 1)]


def test_every_start_and_goal_mark_sits_on_its_cell(svg, fleet):
    model, robots = fleet
    nodes = _nodes(svg)
    left, top, _, _ = _polygon_box(nodes["r1"])
    pitch = cell_pitch(model.warehouse)
    for rm in robots:
        for name, cell in ((f"s{rm.robot}", rm.tasks[0].start), (f"g{rm.robot}", rm.tasks[0].goal)):
            shape = next(nodes[name].iter(f"{SVG}ellipse"), None)
            if shape is not None:
                x, y = float(shape.get("cx")), float(shape.get("cy"))
            else:
                x0, y0, x1, y1 = _polygon_box(nodes[name])
                x, y = (x0 + x1) / 2, (y0 + y1) / 2
            row, col = int((y - top) // pitch), int((x - left) // pitch)
            assert row * 161 + col + 1 == cell, (name, cell, row, col)


def test_the_shades_count_the_robots_paths(fleet):
    model, robots = fleet
    load = path_load(model.warehouse, robots)
    one_cell = next(c for c in sorted(load))
    assert load[one_cell] == sum(one_cell in rm.cells for rm in robots)
    scale = ShadeScale(load.values())
    free = model.warehouse.free_cells()
    text = grid_dot(model, robots)
    counts = [int(n.replace(",", "")) for n in re.findall(r"\(([\d,]+) cells\)", text)]
    assert sum(counts) == len(free) == 5699
    assert len(scale.bands()) == 7 and scale.highs[-1] == max(load.values())
    assert re.search(r"1,000 robots on 63 x 161 cells", text)
    assert text.count("\n") < 6000 and text == grid_dot(model, robots)  # small and deterministic


def test_small_grids_keep_their_numbered_cells():
    from tests.case_study import case_study

    model = case_study()
    text = grid_dot(model, api.robot_models(model))
    assert 'POINT-SIZE="14">70</FONT>' in text and "S1" in text
    assert "<B>robot 1</B>" in text and 'labelloc="b"' in text  # the legend, below the cells
