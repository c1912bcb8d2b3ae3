"""The run log as ``--resume`` reads it: every kind of damage is refused naming the
line and what is wrong (goldens in tests/cases/host/), an intact log rebuilds the
fleet that wrote it, and only a torn last line is dropped.

Golden cases: ``tests/cases/host/<case>.jsonl`` is a log of the case study
(tests/host_attacks.py ``scripted_log``, 6 events) damaged as
``TAMPERS[case]`` says; ``<case>.err`` is what ``lookahead serve --resume``
prints.  ``--update-golden`` writes both again.  The independent check beside
them: the same damage done to a log written now must be refused with the
code and at the line TAMPERS names, and the log before the damage must not.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, check_golden
from host_attacks import TAMPERS, scripted_log, tampered
from host_support import load_model

from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.host.journal import read_journal
from lookahead_dsl.host.run import resumed_fleet

CASES = ROOT / "tests" / "cases" / "host"
SPEC = ROOT / "specs" / "paper_case_study.des"
EVENTS = 6
# The golden cases: every kind of damage but a forged move, whose log would
# have to be made again whenever the spec's hash changes (it is checked below).
GOLDEN = sorted(set(TAMPERS) - {"forged_move"}) + ["spec_changed"]


def serve_resume(log: Path, spec: Path = SPEC, *flags: str) -> subprocess.CompletedProcess:
    """``lookahead serve SPEC --resume LOG`` from the log's folder (paths in the output stay short)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, *flags, "-m", "lookahead_dsl", "serve", str(spec), "--resume", log.name, "--port", "0"],
        cwd=log.parent,
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )


@pytest.fixture(scope="module")
def base_log(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("log") / "run.jsonl"
    scripted_log(load_model(), path, EVENTS)
    return path


@pytest.mark.parametrize("case", GOLDEN)
def test_resume_refuses_a_damaged_log(case, base_log, tmp_path, update_golden):
    source = CASES / f"{case}.jsonl"
    if update_golden:
        CASES.mkdir(parents=True, exist_ok=True)
        if case == "spec_changed":
            shutil.copy(base_log, source)
        else:
            tampered(base_log, case, source)
    log = tmp_path / source.name
    shutil.copy(source, log)
    spec = ROOT / "specs" / "host_tokens.des" if case == "spec_changed" else SPEC
    done = serve_resume(log, spec)
    assert done.returncode == 1 and done.stdout == "", done.stdout + done.stderr
    assert "Traceback" not in done.stderr
    check_golden(CASES / f"{case}.err", done.stderr, update_golden)
    assert log.read_bytes() == source.read_bytes(), "a refused log is left as it was"


@pytest.mark.parametrize("case", sorted(TAMPERS))
def test_each_kind_of_damage_is_found_at_its_line(case, base_log, tmp_path):
    bad = tmp_path / "bad.jsonl"
    line = tampered(base_log, case, bad)
    with pytest.raises(DiagnosticError) as exc:
        resumed_fleet(load_model(), str(bad))
    (d,) = exc.value.diagnostics
    assert (d.code, d.span.line) == (TAMPERS[case][1], line), d.render()
    assert d.span.file == str(bad) and d.hint


def test_an_intact_log_rebuilds_the_fleet_that_wrote_it(tmp_path):
    model = load_model()
    path = tmp_path / "run.jsonl"
    writer = scripted_log(model, path, 20)
    again = resumed_fleet(model, str(path))
    assert again.ended is None and again.fleet.fired == writer.fired == 20
    assert again.fleet.state == writer.state
    assert {r: s.issued for r, s in again.fleet.slots.items()} == {r: s.issued for r, s in writer.slots.items()}
    assert [p.seq for p in again.fleet.outstanding()] == [p.seq for p in writer.outstanding()]


def test_only_a_torn_last_line_is_dropped(tmp_path, base_log):
    path = tmp_path / "run.jsonl"
    data = base_log.read_bytes()
    path.write_bytes(data + data.split(b"\n")[3][:40])  # a crash in the middle of a write
    assert len(read_journal(path)) == data.count(b"\n")
    torn_inside = data.split(b"\n")
    torn_inside[3] = torn_inside[3][:40]
    path.write_bytes(b"\n".join(torn_inside))
    with pytest.raises(DiagnosticError) as exc:
        resumed_fleet(load_model(), str(path))
    assert exc.value.diagnostics[0].span.line == 4


def test_refusals_do_not_rest_on_assert_statements(base_log, tmp_path):
    """Under ``python -O`` (asserts gone) a damaged log is refused the same way."""
    log = tmp_path / "run.jsonl"
    tampered(base_log, "deleted_line", log)
    plain, optimised = serve_resume(log), serve_resume(log, SPEC, "-O")
    assert optimised.returncode == plain.returncode == 1
    assert optimised.stderr == plain.stderr and "error[E854]" in plain.stderr
