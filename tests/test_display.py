"""Automata, compiled warehouses and runs show themselves in Jupyter, and a
missing Graphviz leaves their text instead of an error."""

from __future__ import annotations

import html
import re
import xml.etree.ElementTree as ET

import pytest
from conftest import ROOT, require_module, require_tool

import lookahead_dsl as la
from lookahead_dsl.export import display

SVG = "{http://www.w3.org/2000/svg}"
SPEC = ROOT / "specs" / "paper_case_study.des"


@pytest.fixture(scope="module")
def model():
    return la.load(str(SPEC))


@pytest.fixture(scope="module")
def compiled(model):
    """Robot models only: the plant is over this budget (the grid needs no more)."""
    return la.compile_warehouse(model, budget=1000)


@pytest.fixture(scope="module")
def run(model):
    return la.run(model)


def _bundle(obj) -> dict:
    formatters = require_module("IPython.core.formatters")
    data, _ = formatters.DisplayFormatter().format(obj)
    return data


def _titles(svg: str) -> list[str]:
    return [t.text or "" for t in ET.fromstring(svg).iter(f"{SVG}title")]


def test_render_replay_takes_the_run_itself(model, run):
    robots = la.robot_models(model)
    for fmt in ("svg", "html"):
        assert la.render_replay(model, robots, run, fmt) == la.render_replay(
            model, robots, run.to_json(timing=False), fmt
        )


def test_an_automaton_shows_its_states(compiled):
    require_tool("dot")
    g = compiled.robots[0].automaton
    data = _bundle(g)
    assert data["text/plain"] == repr(g)
    nodes = [t for t in _titles(data["image/svg+xml"]) if t.isdigit()]
    assert sorted(map(int, nodes)) == list(range(g.num_states))
    robot = _bundle(compiled.robots[0])["image/svg+xml"]  # moves as N/E/S/W
    assert {">S<", ">W<"} <= set(re.findall(r">[NESW]<", robot))


def test_a_compiled_warehouse_shows_its_grid(compiled):
    require_tool("neato")
    data = _bundle(compiled)
    assert data["text/plain"] == (
        "Compiled(ROBOT1 34, ROBOT2 25, ROBOT3 25; PLANT not built, SPEC not built, SUPER not built states)"
    )
    titles = set(_titles(data["image/svg+xml"]))
    assert {f"c{k}" for k in range(1, 71)} | {"waiting", "delivery"} <= titles
    # The legend is the graph's label below the cells: one row per robot.
    assert all(f">robot {r}<" in data["image/svg+xml"] for r in (1, 2, 3))


def test_a_run_shows_its_replay(run):
    data = _bundle(run)
    assert data["text/plain"] == f"Run(delivered after {run.events_fired} events, robots 1 2 3, largest SUP(q) 168)"
    svg = ET.fromstring(data["image/svg+xml"])
    robots = [g for g in svg.iter(f"{SVG}g") if g.get("class") == "robot"]
    assert [g.get("data-robot") for g in robots] == ["1", "2", "3"]
    assert int(svg.get("data-frames")) == len(run.steps) + 1
    frame = re.fullmatch(r'<iframe srcdoc="([^"]*)" title="replay" style="[^"]*"></iframe>', data["text/html"])
    assert frame, data["text/html"][:200]
    page = html.unescape(frame.group(1))
    assert page.startswith("<!DOCTYPE html>") and 'id="slider"' in page and data["image/svg+xml"] in page


def test_without_graphviz_the_text_stays(compiled, run, monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))  # no dot, no neato
    for obj in (compiled.robots[0], compiled.robots[0].automaton, compiled):
        assert obj._repr_svg_() is None
        assert set(_bundle(obj)) == {"text/plain"}
    assert run._repr_svg_() is not None  # the replay is drawn without Graphviz


def test_what_is_too_big_to_draw_stays_text(compiled, run, monkeypatch):
    monkeypatch.setattr(display, "MAX_STATES", 33)
    assert compiled.robots[0].automaton._repr_svg_() is None  # 34 states
    monkeypatch.setattr(display, "MAX_CELLS", 69)
    assert compiled._repr_svg_() is None and run._repr_svg_() is None and run._repr_html_() is None


def test_a_run_or_compilation_without_its_spec_stays_text(compiled, run):
    bare = la.Run(run.outcome, run.steps, run.final_state, run.robots)
    assert bare._repr_svg_() is None and bare._repr_html_() is None
    assert la.Compiled(compiled.robots, None, None, None)._repr_svg_() is None
