"""Pictures: the grid (Figs. 3, 4, 6) and automata, as SVG that parses."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from lookahead_dsl.export.dot import dot_text
from lookahead_dsl.export.grid import grid_dot, robot_colour, tint
from lookahead_dsl.export.render import RenderError, render_automaton, render_grid, robot_dot
from lookahead_dsl.warehouse.robots import robot_models
from tests.case_study import case_study
from tests.conftest import require_tool

SVG = "{http://www.w3.org/2000/svg}"


def _nodes(svg: bytes) -> dict[str, ET.Element]:
    root = ET.fromstring(svg)
    return {
        g.find(f"{SVG}title").text: g
        for g in root.iter(f"{SVG}g")
        if g.get("class") == "node"
    }


def _texts(element: ET.Element) -> list[str]:
    return [t.text for t in element.iter(f"{SVG}text") if t.text]


@pytest.fixture(scope="module")
def grid_svg():
    require_tool("neato")
    model = case_study()
    return render_grid(model, robot_models(model), "svg")


def test_grid_has_every_cell_and_the_areas(grid_svg):
    nodes = _nodes(grid_svg)
    assert {f"c{c}" for c in range(1, 71)} <= set(nodes)
    assert {"waiting", "delivery", "legend"} <= set(nodes)
    for c in (1, 32, 70):
        assert str(c) in _texts(nodes[f"c{c}"])
    assert "0 – waiting area" in _texts(nodes["waiting"])
    assert "71 – delivery" in _texts(nodes["delivery"])


def test_grid_marks_each_robots_task(grid_svg):
    nodes = _nodes(grid_svg)
    for k, (s, i, g) in {1: (7, 32, 70), 2: (4, 18, 64), 3: (1, 38, 67)}.items():
        assert f"S{k}" in _texts(nodes[f"c{s}"])
        assert f"I{k}" in _texts(nodes[f"c{i}"])
        assert f"G{k}" in _texts(nodes[f"c{g}"])
    legend = " ".join(_texts(nodes["legend"]))
    assert "start 7, item 32, goal 70" in legend


def test_grid_colours_path_regions():
    model = case_study()
    text = grid_dot(model, robot_models(model))
    red, blue, green = (tint(robot_colour(k)) for k in range(3))
    line = {l.split()[0]: l for l in text.splitlines() if l.startswith("  c") and "->" not in l}
    assert f'fillcolor="{red}"' in line["c42"]  # robot 1 only
    assert "striped" in line["c5"] and red in line["c5"] and blue in line["c5"]
    assert 'fillcolor="white"' in line["c9"]  # nobody's path
    assert '"#2b2b2b"' in line["c33"]  # a rack
    assert text == grid_dot(model, robot_models(model))  # deterministic


def test_robot_model_picture_uses_cells_and_compass_moves():
    """The picture is drawn from the files' DOT writer: each state shows its
    number and its cell, moves are N/E/S/W, the delivery is a double circle."""
    require_tool("dot")
    rm = robot_models(case_study())[0]
    svg = render_automaton(rm, "svg")
    nodes = {n: g for n, g in _nodes(svg).items() if n != "__start"}
    assert sorted(nodes, key=int) == [str(s) for s in range(34)]
    for state, g in nodes.items():
        cell = str(rm.cells[int(state)])
        assert _texts(g) == ([state] if cell == state else [state, cell])
    edges = [g for g in ET.fromstring(svg).iter(f"{SVG}g") if g.get("class") == "edge"]
    moves = {t for e in edges for t in _texts(e)}
    assert moves <= {"N", "E", "S", "W"} and {"E", "S", "W"} <= moves
    assert robot_dot(rm).count("->") == dot_text(rm.automaton).count("->")  # one edge per transition
    marked = [l for l in robot_dot(rm).splitlines() if "doublecircle" in l]
    assert len(marked) == 1 and 'label="33\\n71"' in marked[0]


def test_png_and_pdf():
    require_tool("dot")
    rm = robot_models(case_study())[1]
    assert render_automaton(rm, "png").startswith(b"\x89PNG")
    assert render_automaton(rm, "pdf").startswith(b"%PDF")
    with pytest.raises(RenderError):
        render_automaton(rm, "bmp")
