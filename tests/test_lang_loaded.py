"""``automaton NAME from "FILE"``: a spec that loads the ADS (or .gen) files
a build wrote synthesizes the same supervisor as the spec they came from."""

from __future__ import annotations

import shutil

import pytest
from conftest import ROOT, run_cli

from lookahead_dsl import api
from lookahead_dsl.automata import isomorph
from lookahead_dsl.cli.build import build_automata, write_all
from lookahead_dsl.diagnostics import DiagnosticError

MACH1_ADS = ROOT / "tests" / "cases" / "ads" / "MACH1.ADS"  # written by CTCT


def _built(spec: str, folder, formats=("ads",)) -> dict:
    model = api.load(str(ROOT / "specs" / spec))
    named, _ = build_automata(model, api.DEFAULT_BUDGET)
    write_all(named, list(formats), folder)
    return named


@pytest.mark.parametrize("suffix", [".ADS", ".gen"])
def test_the_small_factory_from_its_files(tmp_path, suffix):
    named = _built("small_factory.des", tmp_path, ("ads", "gen"))
    (tmp_path / "again.des").write_text(
        f'automaton FACT from "FACT{suffix}"\nautomaton SPEC from "SPEC{suffix}"\n'
        "supervisor SUPER = supcon(FACT, SPEC)\n"
    )
    got = api.evaluate(api.load(str(tmp_path / "again.des")))
    assert isomorph(got["SUPER"], named["SUPER"])
    assert got["SUPER"].events == named["SUPER"].events  # names and controllability come back too
    assert list(got["FACT"].transitions()) == list(named["FACT"].transitions())


def test_the_case_study_from_its_ads_files(tmp_path):
    named = _built("paper_case_study.des", tmp_path)
    (tmp_path / "again.des").write_text(
        'automaton PLANT from "PLANT.ADS"\nautomaton SPEC from "SPEC.ADS"\nsupervisor SUPER = supcon(PLANT, SPEC)\n'
    )
    got = api.evaluate(api.load(str(tmp_path / "again.des")))
    assert got["SUPER"].num_states == 18_715
    assert isomorph(got["SUPER"], named["SUPER"])


def test_a_file_ctct_wrote_joins_the_specs_events(tmp_path):
    shutil.copy(MACH1_ADS, tmp_path / "MACH1.ADS")
    text = (
        'automaton MACH1 from "MACH1.ADS"\n'
        "automaton BUF { events { 10 finish1  21 start2 } states e f  initial e  marked e  e -10-> f  f -21-> e }\n"
        "automaton BUFSPEC = selfloop(BUF, [11, 12, 13])\n"
        "supervisor S = supcon(MACH1, BUFSPEC)\n"
    )
    (tmp_path / "uses.des").write_text(text)
    got = api.evaluate(api.load(str(tmp_path / "uses.des")))
    assert got["MACH1"].num_states == 3 and str(got["MACH1"].events[10]) == "finish1"
    r = run_cli("check", "uses.des", cwd=tmp_path)
    assert r.returncode == 0 and "ok (2 automata, 2 compositions)" in r.stdout and not r.stderr, r.stderr


def test_a_loaded_event_must_agree_with_the_spec(tmp_path):
    shutil.copy(MACH1_ADS, tmp_path / "MACH1.ADS")
    (tmp_path / "clash.des").write_text(
        'automaton MACH1 from "MACH1.ADS"\n'
        "automaton M { events { 11 go uncontrollable } states a  initial a  marked a"
        "  a -11-> a }\n"
    )
    with pytest.raises(DiagnosticError) as exc:
        api.load(str(tmp_path / "clash.des"))
    assert "E608" in [d.code for d in exc.value.diagnostics]


def test_a_bad_file_is_reported_where_it_is_named_and_in_the_file(tmp_path):
    (tmp_path / "BAD.ADS").write_text("BAD\nState size:\n2\nTransitions:\n0 11 4\n")
    (tmp_path / "bad.des").write_text('automaton X from "BAD.ADS"\n')
    r = run_cli("check", "bad.des", cwd=tmp_path)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "bad.des:1:18: error[E117]: cannot load `BAD.ADS`: state 4 out of range" in r.stderr
    assert "BAD.ADS:5:6: note: error[E903]" in r.stderr and "help:" in r.stderr


def test_fmt_keeps_the_statement(tmp_path):
    text = 'automaton   PLANT   from "FACT.ADS"\n'
    assert api.format_text(text, "x.des") == 'automaton PLANT from "FACT.ADS"\n'
