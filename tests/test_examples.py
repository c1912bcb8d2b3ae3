"""Every script in examples/ runs as a user would run it, and says the right thing."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import ROOT, require_module, require_tool

EXAMPLES = ROOT / "examples"
TESTS = Path(__file__).resolve().parent

# Each example and the test file that runs it and checks what it says.
RUN_BY = {
    "late_robot.py": "test_example_late_robot.py",
    "paper_table.py": "test_examples.py",
    "render_grid.py": "test_examples.py",
    "small_factory.py": "test_example_small_factory.py",
    "tour.ipynb": "test_notebook.py",
}


def test_every_example_is_run_by_a_test():
    assert sorted(p.name for p in EXAMPLES.iterdir() if p.suffix in (".py", ".ipynb")) == sorted(RUN_BY)
    for example, test in RUN_BY.items():
        runs = re.compile(r'(run_example\(|/ )"' + re.escape(example) + '"')
        assert runs.search((TESTS / test).read_text(encoding="utf-8")), f"{test} does not run {example}"


def _imports(tree: ast.AST):
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from ((a.name, a.asname) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            yield from ((f"{node.module}.{a.name}", a.asname) for a in node.names)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.py")), ids=lambda p: p.name)
def test_examples_use_the_public_api_only(path):
    """``import lookahead_dsl as la`` and nothing deeper; no ``sys.path`` tricks."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    ours = [(name, alias) for name, alias in _imports(tree) if name.split(".")[0] == "lookahead_dsl"]
    assert ours == [("lookahead_dsl", "la")]
    touched = [
        n
        for n in ast.walk(tree)
        if isinstance(n, ast.Attribute) and n.attr == "path" and isinstance(n.value, ast.Name) and n.value.id == "sys"
    ]
    assert not touched, f"{path.name}:{touched[0].lineno}: sys.path"


def run_example(name: str, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        cwd=cwd or ROOT,
        capture_output=True,
        text=True,
        env=env,
    )


def test_paper_table_matches_the_paper():
    done = run_example("paper_table.py")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 8 and "DIFFERS" not in done.stdout
    assert re.search(r"plant states\s+21,250\s+21,250\s+same", done.stdout)
    assert re.search(r"offline supervisor states\s+18,715\s+18,715\s+same", done.stdout)
    assert re.search(r"\(22, 27, 26\)\s+4, 8, 4\s+4, 8, 4\s+same", done.stdout)


def _faudes_machine(faudes, k):
    g = faudes.System()
    for e, ctrl in ((10 * k + 1, True), (10 * k, False), (10 * k + 2, False), (10 * k + 3, True)):
        (g.InsControllableEvent if ctrl else g.InsUncontrollableEvent)(f"e{e}")
    g.InsInitState("idle"), g.InsState("working"), g.InsState("down"), g.SetMarkedState("idle")
    for a, e, b in (("idle", 1, "working"), ("working", 0, "idle"), ("working", 2, "down"), ("down", 3, "idle")):
        g.SetTransition(a, f"e{10 * k + e}", b)
    return g


def _faudes_spec(faudes, moves, loops):
    """A two-state spec over the factory's ten events, ``loops`` selflooped."""
    g = faudes.System()
    for e in (10, 11, 12, 13, 20, 21, 22, 23):
        (g.InsControllableEvent if e % 2 else g.InsUncontrollableEvent)(f"e{e}")
    g.InsInitState("0"), g.InsState("1"), g.SetMarkedState("0")
    for a, e, b in moves:
        g.SetTransition(a, f"e{e}", b)
    for state in ("0", "1"):
        for e in loops:
            g.SetTransition(state, f"e{e}", state)
    return g


def test_small_factory_agrees_with_libfaudes():
    done = run_example("small_factory.py")
    assert done.returncode == 0, done.stderr
    sizes = {m[0]: (int(m[1]), int(m[2])) for m in re.findall(r"^(\w+) \((\d+),(\d+)\)$", done.stdout, re.M)}
    faudes = require_module("faudes")
    fact = faudes.System()
    faudes.Parallel(_faudes_machine(faudes, 1), _faudes_machine(faudes, 2), fact)
    assert sizes["FACT"] == (fact.Size(), fact.TransRelSize())
    buf = _faudes_spec(faudes, [("0", 10, "1"), ("1", 21, "0")], [11, 12, 13, 20, 22, 23])
    br = _faudes_spec(faudes, [("0", 22, "1"), ("1", 23, "0"), ("0", 13, "0")], [10, 11, 12, 20, 21])
    spec, sup = faudes.System(), faudes.System()
    faudes.Parallel(buf, br, spec)
    faudes.SupCon(fact, spec, sup)
    assert sizes["SUPER"] == (sup.Size(), sup.TransRelSize())
    assert "SUPER controllable: True, nonblocking: True" in done.stdout


def test_render_grid_writes_an_svg(tmp_path):
    require_tool("neato")
    out = tmp_path / "grid.svg"
    done = run_example("render_grid.py", str(ROOT / "specs" / "paper_case_study.des"), str(out))
    assert done.returncode == 0, done.stderr
    assert "3 robots" in done.stdout
    titles = {t.text for t in ET.parse(out).iter("{http://www.w3.org/2000/svg}title")}
    assert {"c1", "c70", "waiting", "delivery"} <= titles
    texts = {t.text for t in ET.parse(out).iter("{http://www.w3.org/2000/svg}text")}
    assert {"robot 1", "start 7, item 32, goal 70"} <= texts  # the legend
