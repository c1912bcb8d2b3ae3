"""Pictures whose parts must not collide: the grid's legend must cover no cell,
and nothing of the replay may be cut off at the SVG's edge, on a 6 x 8 grid
with robots of two and three tasks (long legend lines).

The boxes come from the SVG: shapes exactly, text from an upper estimate of
its width and, in headless Chromium, as the browser lays it out.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest
from conftest import require_tool
from picture_boxes import SVG, GraphvizPicture, browser_text_boxes, inside, overlaps, text_box, union, viewbox

from lookahead_dsl import api

MULTI_TASK = """
warehouse { grid 6 x 8  waiting 0  delivery 49  storage 18..19 22..23 34..35 }
events { north 1  east 3  south 5  west 7 }
robot 1 {
  task { start 1  item 18  goal 41 }
  task { start 41  item 35  goal 44 }
}
robot 2 {
  task { start 8  item 23  goal 48 }
  task { start 48  item 22  goal 46 }
  task { start 46  item 19  goal 42 }
}
mutex cells except waiting delivery
"""


@pytest.fixture(scope="module")
def model():
    return api.load_text(MULTI_TASK, "multi.des")


@pytest.fixture(scope="module")
def grid(model):
    require_tool("neato")
    return api.render_grid(model, api.robot_models(model), "svg")


@pytest.fixture(scope="module")
def replay(model):
    trace = api.run(model).to_json(timing=False)
    assert trace["outcome"] == "delivered"
    return api.render_replay(model, api.robot_models(model), trace, "svg")


def _cells(pic: GraphvizPicture) -> dict[str, tuple]:
    return {name: box for name, box in pic.nodes.items() if name[1:].isdigit() or name in ("waiting", "delivery")}


def _legend(pic: GraphvizPicture):
    """The legend's box: a node of its own, or the graph's label."""
    return pic.nodes.get("legend") or pic.label


def test_grid_legend_covers_no_cell(grid):
    pic = GraphvizPicture(grid)
    legend = _legend(pic)
    assert legend is not None, "no legend in the picture"
    assert len(_cells(pic)) == 6 * 8 + 2
    assert [name for name, box in _cells(pic).items() if overlaps(legend, box)] == []
    assert inside(legend, pic.viewbox)
    everything = union(list(pic.nodes.values()) + [legend])
    assert inside(everything, pic.viewbox)


def test_grid_text_in_a_browser_stays_in_its_place(grid):
    chromium = require_tool("chromium")
    pic = GraphvizPicture(grid)
    cells = _cells(pic)
    boxes = browser_text_boxes(grid, chromium)
    legend_texts = [(t, b) for t, b in boxes if t.startswith(("robot ", "start "))]
    assert len(legend_texts) == 4, boxes  # two badges, two task lines
    for text, box in legend_texts:
        assert [name for name, cell in cells.items() if overlaps(box, cell)] == [], text
    for text, box in boxes:
        assert inside(box, pic.viewbox), (text, box, pic.viewbox)
    numbers = {t: b for t, b in boxes if t.isdigit() and f"c{t}" in cells}
    assert all(inside(numbers[str(c)], cells[f"c{c}"]) for c in range(1, 49))


def _replay_parts(svg: bytes):
    """(viewBox, cell boxes, text elements outside the robots' discs)."""
    root = ET.fromstring(svg)
    cells = sorted(
        {
            (float(r.get("x")), float(r.get("y")), float(r.get("x")) + 52, float(r.get("y")) + 52)
            for r in root.iter(f"{SVG}rect")
            if r.get("width") == "52" and r.get("height") == "52"
        }
    )
    discs = {id(t) for g in root.iter(f"{SVG}g") if g.get("class") == "robot" for t in g.iter(f"{SVG}text")}
    texts = [t for t in root.iter(f"{SVG}text") if id(t) not in discs]
    return viewbox(root), cells, texts


def test_replay_legend_and_captions_fit_in_the_picture(replay):
    box, cells, texts = _replay_parts(replay)
    assert len(cells) == 6 * 8
    tasks = ["".join(t.itertext()) for t in texts if "→" in "".join(t.itertext())]
    assert "41 → 35 → 44" in " ".join(tasks) and "46 → 19 → 42" in " ".join(tasks)
    for t in texts:
        assert inside(text_box(t), box), ("".join(t.itertext()), text_box(t), box)
    legend = [t for t in texts if float(t.get("x")) > max(c[2] for c in cells)]
    assert legend, "no legend beside the grid"
    assert [("".join(t.itertext()), c) for t in legend for c in cells if overlaps(text_box(t), c)] == []


def test_replay_text_in_a_browser_fits_in_the_picture(replay):
    chromium = require_tool("chromium")
    box, cells, _ = _replay_parts(replay)
    boxes = browser_text_boxes(replay, chromium)
    assert any("46 → 19 → 42" in t for t, _ in boxes)
    for text, b in boxes:
        assert inside(b, box), (text, b, box)
        if b[0] > max(c[2] for c in cells):  # the legend, beside the grid
            assert not [c for c in cells if overlaps(b, c)], text
