"""Pictures: the grid (Figs. 3, 4, 6) and automata, as SVG that parses."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest
from conftest import require_tool

from lookahead_dsl.export.dot import dot_text
from lookahead_dsl.export.grid import grid_dot, robot_colour, tint
from lookahead_dsl.export.render import RenderError, render_automaton, render_grid, robot_dot
from lookahead_dsl.warehouse.robots import robot_models
from tests.case_study import case_study

SVG = "{http://www.w3.org/2000/svg}"


def _nodes(svg: bytes) -> dict[str, ET.Element]:
    root = ET.fromstring(svg)
    return {g.find(f"{SVG}title").text: g for g in root.iter(f"{SVG}g") if g.get("class") == "node"}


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
    assert {"waiting", "delivery"} <= set(nodes)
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
    graph = ET.fromstring(grid_svg).find(f"{SVG}g")  # the legend is the graph's label, below the grid
    legend = " ".join(t.text for t in graph.findall(f"{SVG}text") if t.text)
    assert "start 7, item 32, goal 70" in legend and "robot 3" in legend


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


def _drawn(svg: bytes) -> tuple[dict[str, list[str]], set[tuple[str, str, str]], dict[str, float]]:
    """(texts of each state, (source, shown event, target) of each edge, x and y of each state)."""
    root = ET.fromstring(svg)
    states, edges, where = {}, set(), {}
    for g in root.iter(f"{SVG}g"):
        title = g.find(f"{SVG}title").text if g.find(f"{SVG}title") is not None else ""
        if g.get("class") == "node" and title != "__start":
            states[title] = _texts(g)
            shape = g.find(f"{SVG}ellipse")
            where[title] = (float(shape.get("cx")), float(shape.get("cy")))
        elif g.get("class") == "edge" and not title.startswith("__start"):
            src, dst = title.split("->")
            edges.add((src, " ".join(_texts(g)), dst))
    return states, edges, where


@pytest.fixture(scope="module")
def factory(tmp_path_factory):
    from conftest import ROOT

    from lookahead_dsl import api

    named = api.evaluate(api.load(str(ROOT / "specs" / "small_factory.des")))
    folder = tmp_path_factory.mktemp("factory")
    for name in ("FACT", "SUPER"):
        api.write_ads(named[name], folder / f"{name}.ADS")
    return named, folder


def test_labels_number_match_the_tct_files_and_condat(factory):
    """With --labels number the picture's states and events are those of the
    ADS files, so condat's "disable at 6: 11" can be read off it."""
    require_tool("dot")
    from lookahead_dsl import api

    named, folder = factory
    states, edges, _ = _drawn(render_automaton(named["SUPER"], "svg", labels="number"))
    sup = api.read_ads(folder / "SUPER.ADS")
    assert {k: v for k, v in states.items()} == {str(s): [str(s)] for s in range(sup.num_states)}
    assert edges == {(str(a), str(e), str(b)) for a, e, b in sup.transitions()}
    fact = api.read_ads(folder / "FACT.ADS")
    plant_events = {e for _, e, _ in fact.transitions()}
    for state, disabled in api.condat(fact, sup).items():  # each disabled event leaves no edge there
        shown = {e for a, e, _ in edges if a == str(state)}
        assert not {str(e) for e in disabled} & shown and set(disabled) <= plant_events


def test_labels_name_and_both(factory):
    require_tool("dot")
    sup = factory[0]["SUPER"]
    states, edges, _ = _drawn(render_automaton(sup, "svg", labels="name"))
    assert states["0"] == ["(idle,idle),(empty,ok)"] and ("0", "start1", "1") in edges
    states, edges, _ = _drawn(render_automaton(sup, "svg", labels="both"))
    assert states["0"] == ["0", "(idle,idle),(empty,ok)"] and ("0", "start1 (11)", "1") in edges
    assert render_automaton(sup, "svg") == render_automaton(sup, "svg", labels="both")  # the default
    rm = robot_models(case_study())[0]
    _, moves, _ = _drawn(render_automaton(rm, "svg", labels="both"))
    assert {e for _, e, _ in moves} <= {"N (11)", "E (13)", "S (15)", "W (17)"}
    _, moves, _ = _drawn(render_automaton(rm, "svg", labels="number"))
    assert {e for _, e, _ in moves} <= {"11", "13", "15", "17"}


def test_layout_top_bottom(factory):
    require_tool("dot")
    sup = factory[0]["SUPER"]
    _, _, lr = _drawn(render_automaton(sup, "svg"))
    _, _, tb = _drawn(render_automaton(sup, "svg", layout="top-bottom"))
    assert min(lr, key=lambda s: lr[s][0]) == "0"  # the initial state leftmost
    assert min(tb, key=lambda s: tb[s][1]) == "0"  # the initial state on top
    assert max(x for x, _ in tb.values()) - min(x for x, _ in tb.values()) < max(x for x, _ in lr.values()) - min(
        x for x, _ in lr.values()
    )
