"""The language's projection, minimisation and complement (``project(A,
[NULL])``, ``minstate(A)``, ``complement(A)``, ``complement(A, [EXTRA])``)
are the kernel's, and ``supcon`` warns about a spec that lacks plant events
or inputs that are not trim."""

from __future__ import annotations

import pytest
from conftest import ROOT

from lookahead_dsl import api
from lookahead_dsl.automata import complement, isomorph, minstate, project
from lookahead_dsl.diagnostics import DiagnosticError

FACTORY = """
automaton MACH1 {
  events { 11 start1  10 finish1  12 break1  13 repair1 }
  states idle working down
  initial idle
  marked idle
  idle -11-> working  working -10-> idle  working -12-> down  down -13-> idle
}
automaton TWICE {
  events { 11 start1  10 finish1 }
  states a b c
  initial a
  marked a c
  a -11-> b  b -10-> c  c -11-> b
}
"""


def test_operations_are_the_kernels():
    text = (
        FACTORY
        + """
automaton SEEN = project(MACH1, [break1, 13])
automaton SMALL = minstate(TWICE)
automaton NOT = complement(TWICE)
automaton NOT_WIDER = complement(TWICE, [12, repair1])
"""
    )
    got = api.evaluate(api.load_text(text, "ops.des"))
    assert isomorph(got["SEEN"], project(got["MACH1"], [12, 13])) and sorted(got["SEEN"].events) == [10, 11]
    assert got["SMALL"].num_states == 2 and isomorph(got["SMALL"], minstate(got["TWICE"]))
    assert isomorph(got["NOT"], complement(got["TWICE"]))
    assert isomorph(got["NOT_WIDER"], complement(got["TWICE"], [12, 13]))
    assert str(got["NOT_WIDER"].events[13]) == "repair1"  # the name the file gives it
    assert {g.name for g in got.values()} == set(got)


@pytest.mark.parametrize(
    "call", ["project(MACH1)", "minstate(MACH1, TWICE)", "complement(MACH1, [11], [12])", "complement([11])"]
)
def test_wrong_arguments(call):
    with pytest.raises(DiagnosticError) as exc:
        api.load_text(FACTORY + f"automaton X = {call}\n", "ops.des")
    assert [d.code for d in exc.value.diagnostics] == ["E703"]


def test_supcon_warns_about_a_spec_without_the_plants_events():
    warnings: list = []
    api.evaluate(api.load_text(FACTORY + "supervisor SUP = supcon(MACH1, TWICE)\n", "w.des"), warnings)
    (w,) = warnings
    assert (w.code, w.severity, w.span.line) == ("W007", "warning", 16)
    assert "lacks the plant's events 12 (break1), 13 (repair1)" in w.message and "selfloop(TWICE, [12, 13])" in w.hint
    warnings = []
    api.evaluate(
        api.load_text(
            FACTORY + "automaton FREE = selfloop(TWICE, [12, 13])\nsupervisor SUP = supcon(MACH1, FREE)\n", "w.des"
        ),
        warnings,
    )
    assert warnings == []


def test_supcon_warns_about_inputs_that_are_not_trim():
    text = (
        FACTORY.replace("marked a c", "marked a") + "automaton FREE = selfloop(TWICE, [12, 13])\n"
        "supervisor SUP = supcon(MACH1, FREE)\n"
    )
    warnings: list = []
    api.evaluate(api.load_text(text, "w.des"), warnings)
    assert [(w.code, w.message.split(": ", 1)[1]) for w in warnings] == [
        ("W008", "the spec FREE is not trim (2 of 3 states are unreachable or cannot reach a marker state)")
    ]


def test_synth_and_check_print_the_warnings(tmp_path):
    from conftest import run_cli

    path = tmp_path / "w.des"
    path.write_text(FACTORY + "supervisor SUP = supcon(MACH1, TWICE)\n")
    for command in ("check", "synth"):
        r = run_cli(command, path)
        assert r.returncode == 0, r.stderr
        assert f"{path}:16:1: warning[W007]" in r.stderr and "help: to leave them free" in r.stderr


def test_supnorm_supreduce_natobs_are_the_kernels():
    from lookahead_dsl.automata import natobs, supnorm, supreduce

    model = api.load(str(ROOT / "specs" / "small_factory.des"))
    text = (
        (ROOT / "specs" / "small_factory.des").read_text()
        + """
supervisor SMALL = supreduce(FACT, SUPER)
spec NORMAL = supnorm(SPEC, FACT, [break1, 22])
automaton SEEN = natobs(FACT, [10, 20])
"""
    )
    got = api.evaluate(api.load_text(text, str(ROOT / "specs" / "x.des")))
    base = api.evaluate(model)
    assert got["SMALL"].num_states == 3 and isomorph(got["SMALL"], supreduce(base["FACT"], base["SUPER"]))
    assert isomorph(got["NORMAL"], supnorm(base["SPEC"], base["FACT"], [12, 22]))
    assert isomorph(got["SEEN"], natobs(base["FACT"], [10, 20])[0]) and sorted(got["SEEN"].events) == [10, 20]
