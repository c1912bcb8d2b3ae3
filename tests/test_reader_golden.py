"""Golden diagnostics of the trace reader (`lookahead render SPEC --replay TRACE`).

Each trace in tests/cases/trace/ (run JSON ``*.json``, event traces
``*.jsonl`` with the field in their header) names the code it is about in an `"expect"`
field (a field the reader ignores); the test checks the exact stderr against
<case>.err, that this code is reported at a position, that the run exits 1
and that no page is written.  Every code the reader raises has a case.
Rewrite the .err files with `pytest --update-golden`.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest
from conftest import ROOT, check_golden

from lookahead_dsl.cli import main

CASES = ROOT / "tests" / "cases" / "trace"
CASE_FILES = sorted([*CASES.glob("*.json"), *CASES.glob("*.jsonl")])  # run JSON, event traces
SPEC = "specs/paper_case_study.des"
READERS = [ROOT / "lookahead_dsl" / "export" / name for name in ("trace_json.py", "trace_read.py")]
POSITIONED = re.compile(r"^\S+:\d+:\d+: error\[(E9\d\d)\]", re.M)


def _expected(case: Path) -> str:
    found = re.search(r'"expect": "(E9\d\d)"', case.read_text(encoding="utf-8", errors="replace"))
    assert found, f'{case.name} has no "expect" field'
    return found.group(1)


@pytest.mark.parametrize("case", CASE_FILES, ids=[c.stem for c in CASE_FILES])
def test_trace_case(case: Path, tmp_path, capsys, update_golden, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "replay.html"
    status = main(["render", SPEC, "--replay", str(case.relative_to(ROOT)), "-o", str(out)])
    err = capsys.readouterr().err
    check_golden(case.with_suffix(".err"), err, update_golden)
    assert status == 1 and not out.exists()
    assert POSITIONED.findall(err) == [_expected(case)], err
    assert "Traceback" not in err


def test_every_reader_code_has_a_case():
    raised = {code for reader in READERS for code in re.findall(r'"(E9\d\d)"', reader.read_text(encoding="utf-8"))} - {
        "E901"
    }
    covered = {_expected(c) for c in CASE_FILES}
    assert raised and raised <= covered, f"codes without a case in tests/cases/trace/: {sorted(raised - covered)}"


def test_the_good_trace_of_each_case_renders(tmp_path, monkeypatch):
    """The cases are one fault each: the trace they were made from renders."""
    monkeypatch.chdir(ROOT)
    good = json.loads((ROOT / "tests" / "cases" / "online" / "paper_smallest.trace.json").read_text())
    good["steps"] = good["steps"][:3]
    path = tmp_path / "good.json"
    path.write_text(json.dumps(good), encoding="utf-8")
    assert main(["render", SPEC, "--replay", str(path), "-o", str(tmp_path / "r.html")]) == 0
    assert os.path.getsize(tmp_path / "r.html") > 1000
