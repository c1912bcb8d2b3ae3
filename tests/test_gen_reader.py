"""The libFAUDES ``.gen`` reader: our files and libFAUDES' own read back as
the automata they hold; bad files get positioned diagnostics, never a
traceback; reads are bounded."""

from __future__ import annotations

import os

import pytest
from conftest import ROOT, require_module
from des_strategies import automata
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from peers import stdout_silenced, to_faudes

from lookahead_dsl import api
from lookahead_dsl.automata import Automaton, Event, isomorph
from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.formats import gen_text, parse_gen, read_gen
from lookahead_dsl.formats.reading import MAX_FILE_BYTES

LABELS = [1, 2, 3, 4, 10, 11]


def _same(a: Automaton, b: Automaton) -> None:
    """Equal as the files carry them: alphabet (labels, names, control),
    numbered transitions, initial and marker states."""
    assert a.events == b.events
    assert list(a.transitions()) == list(b.transitions())
    assert (a.initial, a.marked) == (b.initial, b.marked)


@settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(automata("G", LABELS, 5), st.lists(st.sampled_from(["go", "stop", "a_b", "x_"]), min_size=6, max_size=6))
def test_our_files_read_back(g, names):
    named = Automaton(
        g.name,
        {l: Event(l, e.controllable, names[i] if i % 2 else None) for i, (l, e) in enumerate(sorted(g.events.items()))},
        g.delta,
        g.initial,
        g.marked,
    )
    _same(parse_gen(gen_text(named)), named)


def test_every_automaton_of_the_generic_specs_reads_back():
    for spec in ("small_factory.des", "transfer_line.des"):
        for name, g in api.evaluate(api.load(str(ROOT / "specs" / spec))).items():
            back = parse_gen(gen_text(g), name + ".gen")
            _same(back, g)
            assert back.name == name


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(automata("G", LABELS, 5), st.booleans())
def test_files_libfaudes_writes_read_back(tmp_path_factory, g, xml):
    faudes = require_module("faudes")
    path = tmp_path_factory.mktemp("gen") / "G.gen"
    fg = to_faudes(faudes, g)
    fg.Name("from libFAUDES")
    with stdout_silenced():
        fg.XWrite(str(path)) if xml else fg.Write(str(path))
    back = read_gen(path)
    assert back.name == "from libFAUDES"
    assert isomorph(back, g)
    assert {l: e.controllable for l, e in back.events.items()} == {l: e.controllable for l, e in g.events.items()}


def test_names_without_a_number_are_numbered_in_file_order_with_tct_parity():
    g = parse_gen(
        '<Generator name="M">\n<Alphabet> alpha +C+ beta gamma +CF+ x_2 "delta" +o+ </Alphabet>\n'
        "<States> idle busy#7 </States>\n<TransRel> idle alpha busy 7 beta idle idle x_2 idle"
        " </TransRel>\n<InitStates> idle </InitStates> <MarkedStates> 7 </MarkedStates>\n</Generator>\n"
    )
    assert {str(e): (l, e.controllable) for l, e in g.events.items()} == {
        "alpha": (1, True),
        "beta": (4, False),
        "gamma": (3, True),
        "x": (2, False),
        "delta": (6, False),
    }
    assert list(g.transitions()) == [(0, 1, 1), (0, 2, 0), (1, 4, 0)]
    assert g.state_labels == ("idle", "busy") and g.marked == {1}


def test_consecutive_states_and_the_older_layout():
    g = parse_gen(
        '<Generator> "OLD" <Alphabet> e11 +C+ </Alphabet> <States> <Consecutive> 1 4 </Consecutive>'
        " </States> <TransRel> 1 e11 2 2 e11 3 </TransRel> <InitStates> 1 </InitStates>"
        " <MarkedStates> <Consecutive> 3 4 </Consecutive> </MarkedStates> </Generator>"
    )
    assert (g.name, g.num_states, sorted(g.marked), g.state_labels) == ("OLD", 4, [2, 3], None)
    assert g.events == {11: Event(11, True)}


def test_no_initial_state_is_the_empty_automaton():
    g = parse_gen("<Generator> <Alphabet> a </Alphabet> <States> 1 </States> </Generator>", "E.gen")
    assert g.is_empty() and g.name == "E" and [e.label for e in g.events.values()] == [2]


BAD = {
    "not-a-generator": ("<Alphabet> a </Alphabet>", "E921", 1, 1),
    "lone-angle": ("<Generator>\n<States> 1 < </States>", "E921", 2, 12),
    "open-string": ('<Generator>\n<Alphabet> "a </Alphabet>', "E921", 2, 12),
    "unclosed-section": ("<Generator>\n<States> 1\n</Generator>", "E921", 3, 1),
    "no-end": ("<Generator>\n<States> 1 </States>", "E921", 2, 12),
    "stray-word": ('<Generator name="x">\n<States> 1 </States> 2 </Generator>', "E921", 2, 22),
    "short-triple": (
        "<Generator><Alphabet> a </Alphabet><States> 1 </States>\n<TransRel> 1 a </TransRel></Generator>",
        "E921",
        2,
        14,
    ),
    "bad-consecutive": ("<Generator><States>\n<Consecutive> 1 </Consecutive></States></Generator>", "E921", 2, 1),
    "unknown-state": (
        "<Generator><Alphabet> a </Alphabet><States> 1 </States>\n<TransRel> 1 a 9 </TransRel></Generator>",
        "E922",
        2,
        16,
    ),
    "unknown-event": (
        "<Generator><Alphabet> a </Alphabet><States> 1 </States>\n<TransRel> 1 b 1 </TransRel></Generator>",
        "E922",
        2,
        14,
    ),
    "state-twice": ("<Generator><States> 1\n 1 </States></Generator>", "E922", 2, 2),
    "event-twice": ("<Generator><Alphabet> a\n a </Alphabet></Generator>", "E922", 2, 2),
    "two-targets": (
        "<Generator><Alphabet> a </Alphabet><States> 1 2 </States><TransRel>\n1 a 1\n1 a 2\n</TransRel></Generator>",
        "E923",
        3,
        1,
    ),
    "two-initial": ("<Generator><States> 1 2 </States>\n<InitStates> 1 2 </InitStates></Generator>", "E923", 2, 16),
    "xml-two-initial": (
        '<Generator><StateSet>\n<State id="1"><Initial/></State>\n<State id="2"><Initial/></State>'
        "</StateSet></Generator>",
        "E923",
        3,
        15,
    ),
    "same-number": ("<Generator><Alphabet> a_11 +C+\n b_11 </Alphabet></Generator>", "E924", 2, 2),
    "too-many-states": (
        "<Generator><States>\n<Consecutive> 1 3000000 </Consecutive></States></Generator>",
        "E925",
        2,
        17,
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_files_get_positioned_diagnostics(case):
    text, code, line, col = BAD[case]
    with pytest.raises(DiagnosticError) as exc:
        parse_gen(text, "bad.gen")
    first = exc.value.diagnostics[0]
    assert (first.code, first.span.file, first.span.line, first.span.col) == (code, "bad.gen", line, col), first
    assert first.hint or first.notes


def test_a_nondeterministic_file_points_at_both_transitions():
    with pytest.raises(DiagnosticError) as exc:
        parse_gen(BAD["two-targets"][0], "bad.gen")
    (d,) = exc.value.diagnostics
    assert "state `1` has event `a` to two states" in d.message
    assert [(s.line, s.col) for s, _ in d.notes] == [(2, 1)]


def test_reads_are_bounded(tmp_path):
    big = tmp_path / "BIG.gen"
    with open(big, "wb") as f:
        f.truncate(MAX_FILE_BYTES + 1)
    folder = tmp_path / "DIR.gen"
    folder.mkdir()
    fifo = tmp_path / "FIFO.gen"
    os.mkfifo(fifo)  # opened without blocking, refused unread
    for path, words in (
        (big, "larger than 16 MiB"),
        (folder, "not a regular file"),
        (fifo, "not a regular file"),
        (tmp_path / "none.gen", "No such file"),
    ):
        with pytest.raises(DiagnosticError) as exc:
            read_gen(path)
        assert exc.value.diagnostics[0].code == "E901" and words in exc.value.diagnostics[0].message


def test_deep_nesting_is_no_recursion():
    text = "<Generator>" + "<X>" * 200_000 + "</X>" * 200_000 + "</Generator>"
    assert parse_gen(text).is_empty()


VALID = gen_text(api.evaluate(api.load(str(ROOT / "specs" / "small_factory.des")))["SUPER"])


@settings(max_examples=400, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(st.integers(0, len(VALID) - 1), st.integers(0, 40), st.text(max_size=8))
def test_mangled_files_give_diagnostics_or_automata(start, length, insert):
    text = VALID[:start] + insert + VALID[start + length :]
    try:
        g = parse_gen(text, "m.gen")
    except DiagnosticError as exc:
        assert exc.diagnostics and all(d.code.startswith("E92") for d in exc.diagnostics)
        assert all(d.span is not None and d.span.line >= 1 for d in exc.diagnostics)
    else:
        assert isinstance(g, Automaton)


def test_the_tct_commands_take_gen_files(tmp_path):
    faudes = require_module("faudes")
    from conftest import run_cli

    model = api.evaluate(api.load(str(ROOT / "specs" / "small_factory.des")))
    for name in ("FACT", "SPEC"):
        api.write_gen(model[name], tmp_path / f"{name}.gen")
    r = run_cli("tct", "supcon", "SUP.gen", "FACT.gen", "SPEC.gen", cwd=tmp_path)
    assert r.returncode == 0 and r.stdout == "SUP (12,24)\n", r.stderr
    assert isomorph(read_gen(tmp_path / "SUP.gen"), model["SUPER"])
    with stdout_silenced():
        theirs = faudes.System(str(tmp_path / "SUP.gen"))
    assert (theirs.Size(), theirs.TransRelSize()) == (12, 24)
    r = run_cli("tct", "supcon", "X.ADS", "FACT.gen", "SPEC.ADS", cwd=tmp_path)
    assert r.returncode == 1 and "SPEC.ADS" in r.stderr and "Traceback" not in r.stderr
    (tmp_path / "BAD.gen").write_text("<Generator>\n<States> 1 < </States>\n")
    r = run_cli("tct", "info", "BAD.gen", cwd=tmp_path)
    assert r.returncode == 1 and "BAD.gen:2:12: error[E921]" in r.stderr and "^" in r.stderr
