"""TCT ADS files (CTCT layout, tolerant reader), DOT and libFAUDES .gen."""

from __future__ import annotations

import json
import re

import pytest
from conftest import ROOT, check_golden, require_module, require_tool
from des_strategies import automata
from hypothesis import HealthCheck, given, settings
from peers import Tct, faudes_size, to_faudes
from small_factory import machine, small_factory

from lookahead_dsl.automata import Automaton, Event, isomorph, supcon
from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.export.dot import dot_text, write_dot
from lookahead_dsl.formats.ads import ads_text, parse_ads, read_ads, write_ads
from lookahead_dsl.formats.gen import write_gen

CASES = ROOT / "tests" / "cases" / "ads"
MACH1_ADS = CASES / "MACH1.ADS"  # written by CTCT (Wonham's MACH1)


def test_mach1_is_written_byte_for_byte(tmp_path):
    out = write_ads(machine("MACH1", 1), tmp_path / "MACH1.ADS")
    assert out.path.read_bytes() == MACH1_ADS.read_bytes()
    assert out.states == {0: 0, 1: 1, 2: 2} and out.warnings == ()


def test_ctct_file_reads_and_rewrites_identically():
    g = read_ads(MACH1_ADS)
    assert (g.name, g.num_states, g.num_transitions, sorted(g.marked)) == ("MACH1", 3, 4, [0])
    assert {l: e.controllable for l, e in g.events.items()} == {10: False, 11: True, 12: False, 13: True}
    assert ads_text(g) == MACH1_ADS.read_text()


def test_initial_state_becomes_zero_and_map_is_written(tmp_path):
    ev = [Event(1, True), Event(2, False)]
    g = Automaton.build(
        "R", ev, 3, [(2, 1, 0), (0, 2, 1), (1, 1, 2)], initial=2, marked=[1], state_labels=["a", "b", ("c", 7)]
    )
    out = write_ads(g, tmp_path / "R.ADS")
    back = read_ads(out.path)
    assert back.initial == 0 and isomorph(g, back)
    assert out.states == {0: ("c", 7), 1: "a", 2: "b"}
    data = json.loads((tmp_path / "R.json").read_text())
    assert data["states"] == {"0": ["c", 7], "1": "a", "2": "b"}
    assert data["events"]["1"] == {"original": 1, "controllable": True, "name": None}
    assert back.marked == {2}  # old state 1 is now 2


def test_small_factory_round_trip_and_tct_agree(tmp_path):
    pitct = require_module("pitct")
    tct = Tct(pitct, tmp_path / "tct")
    sf = small_factory()
    for name, g in sf.items():
        path = write_ads(g, tmp_path / f"{name}.ADS").path
        back = read_ads(path)
        assert isomorph(g, back), name
        tct.create(name, back)
        assert tct.size(name) == (g.num_states, g.num_transitions), name
    pitct.supcon("TCTSUPER", "FACT", "SPEC")
    assert tct.size("TCTSUPER") == (12, 24)
    assert pitct.isomorph("TCTSUPER", "SUPER")
    # same numbering as TCT: our SUPER.ADS holds exactly TCT's transitions and marks
    ours, theirs = read_ads(tmp_path / "SUPER.ADS"), tct.automaton("TCTSUPER")
    assert list(ours.transitions()) == sorted(theirs.transitions()) and ours.marked == theirs.marked
    pitct.sync("TCTFACT", "MACH1", "MACH2")
    assert list(read_ads(tmp_path / "FACT.ADS").transitions()) == sorted(tct.automaton("TCTFACT").transitions())


@pytest.mark.filterwarnings("ignore:Too many number of state")
@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(plant=automata("P", [1, 2, 3, 4, 5], 5), spec=automata("E", [1, 2, 3, 4, 6], 4))
def test_written_files_read_back_and_agree_with_tct(plant, spec, tmp_path_factory):
    pitct = require_module("pitct")
    folder = tmp_path_factory.mktemp("ads")
    tct = Tct(pitct, folder / "tct")
    ours = supcon(plant, spec, name="SUP")
    for g in (plant, spec, ours):
        back = read_ads(write_ads(g, folder / f"{g.name}.ADS").path)
        assert isomorph(g, back)
        if not g.is_empty():
            tct.create(g.name, back)
            assert tct.size(g.name) == (g.num_states, g.num_transitions)
    pitct.supcon("TCTSUP", "P", "E")
    assert tct.size("TCTSUP") == (ours.num_states, ours.num_transitions)
    if not ours.is_empty():
        assert pitct.isomorph("TCTSUP", "SUP")


def test_parity_breaking_events_are_renumbered_with_a_warning(tmp_path):
    g = Automaton.build("W", [Event(11, False, "slip"), Event(3, True)], 2, [(0, 3, 1), (1, 11, 0)], marked=[0])
    out = write_ads(g, tmp_path / "W.ADS")
    assert [d.code for d in out.warnings] == ["W901"]
    assert "11 -> 12" in out.warnings[0].message
    back = read_ads(out.path)
    assert sorted(back.events) == [3, 12] and not back.events[12].controllable
    assert out.events == {3: 3, 12: 11}
    events = json.loads((tmp_path / "W.json").read_text())["events"]
    assert events["12"] == {"original": 11, "controllable": False, "name": "slip"}


TOLERANT = """\
# hand-written, with comments and variants

  BUFFER   # the name

STATE SIZE (State set will be (0,1....,size-1)):
# <-- Enter state size, in range 0 to 2000000, on line below.

   2

Marker states:
# To mark ALL states, enter *.
*

Vocal states:
1 10

Transitions:
# Transition_Label in range 0 to 999.
0 10 1
[1,21,0]   # TCT's printdes style also works

"""


def test_tolerant_reader():
    g = parse_ads(TOLERANT, "buf.ADS")
    assert g.name == "BUFFER" and g.num_states == 2 and g.marked == {0, 1}
    assert sorted(g.transitions()) == [(0, 10, 1), (1, 21, 0)]
    assert parse_ads("State size:\n0\n", "EMPTY.ADS").is_empty()
    assert parse_ads("State size:\n1\nTransitions:\n", "ONE.ADS").name == "ONE"
    # separators alone make a blank line, in every section
    odd = parse_ads("X\nState size:\n,\n2\nMarker states:\n()\nVocal states:\n)\nTransitions:\n[ ]\n0 11 1\n", "x.ADS")
    assert odd.num_states == 2 and sorted(odd.transitions()) == [(0, 11, 1)] and not odd.marked


BAD = [
    ("X\nState size:\ntwo\n", "x.ADS:3:1: error[E904]: expected the state size, found `two`"),
    ("X\nMarker states:\n0\n", "x.ADS:3:1: error[E902]: no state size"),
    ("X\nState size:\n2\n3\n", "x.ADS:4:1: error[E902]: a second state size `3`"),
    ("X\nState size:\n2\nMarker states:\n0\n 7\n", "x.ADS:6:2: error[E903]: state 7 out of range (states are 0 to 1)"),
    (
        "X\nState size:\n2\nTransitions:\n0 1\n",
        "x.ADS:5:1: error[E904]: expected a transition `source label target` (3 numbers), found 2",
    ),
    ("X\nState size:\n2\nTransitions:\n0 1 1\n0 1 0\n", "x.ADS:6:1: error[E905]: state 0 has event 1 to both 1 and 0"),
    ("X\nState size:\n2\nTransitions:\n0 10000 1\n", "x.ADS:5:3: error[E906]: event label 10000 out of range"),
    ("X\nY\nState size:\n1\n", "x.ADS:2:1: error[E907]: unexpected text `Y` before the first section"),
    ("X\nState size:\n2\nMarker states:\nzero\n", "x.ADS:5:1: error[E904]: expected a marker state, found `zero`"),
    (
        "X\nState size:\n99999999999\n",
        "x.ADS:3:1: error[E902]: state size 99,999,999,999 is above TCT's limit of 2,000,000",
    ),
    ("X\nState size:\n1_0\n", "x.ADS:3:1: error[E904]: expected the state size, found `1_0`"),
    ("X\nState size:\n2\nMarker states:\n\u0661\n", "x.ADS:5:1: error[E904]: expected a marker state, found `\u0661`"),
]


@pytest.mark.parametrize("text,first", BAD, ids=[b[1].split("[")[1][:4] + str(i) for i, b in enumerate(BAD)])
def test_bad_files_give_positions_and_hints(text, first):
    with pytest.raises(DiagnosticError) as info:
        parse_ads(text, "x.ADS")
    d = info.value.diagnostics[0]
    assert d.render().splitlines()[0] == first
    assert d.hint


def test_missing_file_is_e901(tmp_path):
    with pytest.raises(DiagnosticError) as info:
        read_ads(tmp_path / "nope.ADS")
    assert info.value.diagnostics[0].code == "E901"


def test_dot_is_deterministic_and_valid(tmp_path, update_golden):
    sup = small_factory()["SUPER"]
    text = dot_text(sup)
    check_golden(CASES / "SUPER.dot", text, update_golden)
    # invariants: one node line per state, one edge per transition, styles right
    assert len(re.findall(r"^  \d+ \[label=", text, re.M)) == sup.num_states
    edges = re.findall(r"^  (\d+) -> (\d+) \[label=\"(\d+)\"(, style=dashed)?\];", text, re.M)
    assert sorted((int(a), int(l), int(b)) for a, b, l, _ in edges) == sorted(sup.transitions())
    assert all(bool(dashed) == (int(l) % 2 == 0) for _, _, l, dashed in edges)
    assert text.count("doublecircle") == len(sup.marked) and "__start -> 0;" in text
    assert dot_text(sup) == text
    dot = require_tool("dot")
    import subprocess

    path = write_dot(sup, tmp_path / "SUPER.dot")
    subprocess.run([dot, "-Tsvg", str(path), "-o", str(tmp_path / "SUPER.svg")], check=True)


def test_gen_loads_in_libfaudes(tmp_path):
    faudes = require_module("faudes")
    sf = small_factory()
    for name in ("FACT", "SUPER"):
        g = sf[name]
        path = write_gen(g, tmp_path / f"{name}.gen")
        loaded = faudes.Generator(str(path))
        assert faudes_size(loaded) == (g.num_states, g.num_transitions)
        system = faudes.System(str(path))
        assert system.ControllableEvents().Size() == len(g.controllable)
        assert faudes.LanguageEquality(system, to_faudes(faudes, g))
    named = Automaton.build("N", [Event(11, True, "start"), Event(10, False)], 2, [(0, 11, 1), (1, 10, 0)])
    text = write_gen(named, tmp_path / "N.gen").read_text()
    assert "start_11 +C+" in text and "e10\n" in text
    assert faudes.System(str(tmp_path / "N.gen")).Size() == 2


def test_state_map_restores_labels_and_events(tmp_path):
    g = Automaton.build(
        "W",
        [Event(11, False, "slip"), Event(3, True, "go")],
        2,
        [(0, 3, 1), (1, 11, 0)],
        initial=1,
        marked=[0],
        state_labels=[("a", 1), "b"],
    )
    path = write_ads(g, tmp_path / "W.ADS").path
    back = read_ads(path, state_map=True)
    assert back.events == g.events
    assert [back.label_of(s) for s in range(2)] == ["b", ("a", 1)]
    assert isomorph(back, g)
    (tmp_path / "W.json").write_text("{not json")
    assert read_ads(path, state_map=True).state_labels is None  # a broken map is ignored


def test_outputs_do_not_depend_on_construction_order():
    from lookahead_dsl.formats.gen import gen_text

    fact = small_factory()["FACT"]
    triples = list(fact.transitions())
    shuffled = Automaton.build(
        "FACT",
        reversed(list(fact.events.values())),
        fact.num_states,
        reversed(triples),
        marked=sorted(fact.marked, reverse=True),
        state_labels=fact.state_labels,
    )
    assert list(shuffled.delta[0]) != list(fact.delta[0])  # really built in another order
    for render in (ads_text, dot_text, gen_text):
        assert render(shuffled) == render(fact)


def test_labels_tct_cannot_carry_are_renumbered_and_read_back(tmp_path):
    # 9998 controllable has no free odd label above 9999; 12345 is outside TCT's range.
    g = Automaton.build(
        "Z",
        [Event(9999, True), Event(9998, True), Event(12345, False)],
        2,
        [(0, 9999, 1), (1, 9998, 0), (1, 12345, 1)],
        marked=[0],
    )
    out = write_ads(g, tmp_path / "Z.ADS")
    assert [d.code for d in out.warnings] == ["W901"]
    assert out.events == {0: 12345, 1: 9998, 9999: 9999}
    back = read_ads(out.path, state_map=True)
    assert isomorph(g, back) and sorted(back.events) == [9998, 9999, 12345]


def test_more_events_than_tct_labels_is_e908(tmp_path):
    events = [Event(2 * k + 1, True) for k in range(5000)] + [Event(20_001, True)]
    g = Automaton.build("FULL", events, 1, [(0, e.label, 0) for e in events])
    with pytest.raises(DiagnosticError) as info:
        write_ads(g, tmp_path / "FULL.ADS")
    assert info.value.diagnostics[0].code == "E908" and "FULL" in info.value.diagnostics[0].message
