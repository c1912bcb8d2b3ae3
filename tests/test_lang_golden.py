"""Golden error cases of `lookahead check`: tests/cases/check/<case>.des beside <case>.err.

Each case names the code it is about in a header comment (`# expect: E301`);
beside the exact stderr, the test checks that this code is reported, that the
run fails exactly when an error is reported, and that every code in the
catalogue has a case.  A case about a robot-model code (E45x: `check`
builds the robot models too) is also checked against what building them
raises.  Rewrite the .err files with `pytest --update-golden`.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
from conftest import ROOT, check_golden

from lookahead_dsl.api import load, robot_models
from lookahead_dsl.cli import main
from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.diagnostics.codes import LANGUAGE as CODES
from lookahead_dsl.diagnostics.codes import WAREHOUSE as WAREHOUSE_CODES

CASES = ROOT / "tests" / "cases" / "check"
CASE_FILES = sorted(CASES.glob("*.des"))
EXPECT = re.compile(r"^# expect: ([EW]\d{3})$", re.M)
REPORTED = re.compile(r"^\S+: (?:error|warning)\[([EW]\d{3})\]", re.M)
# `check` also builds the robot models, so it may report the warehouse
# compiler's codes (E45x) beside the language's.


def _run_check(case: Path, capsys) -> tuple[int, str, str]:
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        status = main(["check", str(case.relative_to(ROOT))])
    finally:
        os.chdir(cwd)
    out = capsys.readouterr()
    # An absolute path (a missing include's) names the checkout as <ROOT>.
    return status, out.out, out.err.replace(str(ROOT), "<ROOT>")


@pytest.mark.parametrize("case", CASE_FILES, ids=[c.stem for c in CASE_FILES])
def test_check_case(case: Path, capsys, update_golden):
    status, out, err = _run_check(case, capsys)
    check_golden(case.with_suffix(".err"), err, update_golden)
    expected = EXPECT.search(case.read_bytes().decode("utf-8", "replace"))
    assert expected, f"{case.name} has no `# expect: CODE` header"
    reported = REPORTED.findall(err)
    assert expected.group(1) in reported, f"{case.name}: expected {expected.group(1)}, got {reported}"
    has_error = any(code.startswith("E") for code in reported)
    assert status == (1 if has_error else 0)
    assert ("ok (" in out) == (not has_error)
    if has_error:
        assert err.rstrip().splitlines()[-1].startswith(str(case.relative_to(ROOT)) + ": ")


def _expected_code(case: Path) -> str | None:
    found = EXPECT.search(case.read_bytes().decode("utf-8", "replace"))
    return found.group(1) if found else None


PATH_CASES = [c for c in CASE_FILES if _expected_code(c) in WAREHOUSE_CODES]


@pytest.mark.parametrize("case", PATH_CASES, ids=[c.stem for c in PATH_CASES])
def test_path_errors_are_what_the_build_raises(case: Path, monkeypatch):
    """A case about a robot-model code loads clean and fails where `run` would."""
    monkeypatch.chdir(ROOT)
    model = load(str(case.relative_to(ROOT)))
    with pytest.raises(DiagnosticError) as exc:
        robot_models(model)
    assert _expected_code(case) in [d.code for d in exc.value.diagnostics]


def test_every_code_has_a_case():
    covered = set()
    for case in CASE_FILES:
        covered.update(EXPECT.findall(case.read_bytes().decode("utf-8", "replace")))
    missing = sorted(set(CODES) - covered)
    assert not missing, f"codes without a golden case in tests/cases/check/: {missing}"


def test_every_reported_code_is_in_the_catalogue():
    for err in sorted(CASES.glob("*.err")):
        for code in REPORTED.findall(err.read_text(encoding="utf-8")):
            assert code in CODES or code in WAREHOUSE_CODES, f"{err.name}: {code} is not a language or warehouse code"


def test_no_stale_golden_files():
    stale = [e.name for e in CASES.glob("*.err") if not e.with_suffix(".des").exists()]
    assert not stale, f"golden files without a case: {stale}"


def test_enough_cases():
    assert len(CASE_FILES) >= 40


def test_every_code_in_the_language_source_is_in_the_catalogue():
    used = set()
    for folder in ("syntax", "semantics"):
        for path in sorted((ROOT / "lookahead_dsl" / folder).glob("*.py")):
            used.update(re.findall(r'"([EW]\d{3})"', path.read_text(encoding="utf-8")))
    assert used, "no codes found: the pattern is wrong"
    assert used <= set(CODES), sorted(used - set(CODES))
    assert set(CODES) <= used, f"catalogued but never used: {sorted(set(CODES) - used)}"
