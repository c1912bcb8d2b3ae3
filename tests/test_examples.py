"""Every script in examples/ runs as a user would run it, and says the right thing."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path


from conftest import ROOT, require_module, require_tool

EXAMPLES = ROOT / "examples"


def run_example(name: str, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        cwd=cwd or ROOT, capture_output=True, text=True, timeout=120, env=env,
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
    assert {"c1", "c70", "waiting", "delivery", "legend"} <= titles
