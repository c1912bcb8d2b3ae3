"""The language's public entry points, the grammar file and its conflicts."""

from __future__ import annotations

import logging

import pytest
from conftest import ROOT

from lookahead_dsl.api import DiagnosticError, check, format_text, load, load_text
from lookahead_dsl.syntax.grammar import grammar_text, keywords


def test_load_text_raises_with_every_error_sorted():
    text = (
        "warehouse { grid 7 x 10  storage 32 }\n"
        "robot 1 { start 7 item 31 goal 70 }\n"
        "lookahead 0\n"
        "robot 2 { start 4 item 32 goal 99 }\n"
    )
    with pytest.raises(DiagnosticError) as exc:
        load_text(text, "x.des")
    codes = [(d.span.line, d.code) for d in exc.value.diagnostics]
    assert codes == [(2, "E302"), (3, "E401"), (4, "E301")]


def test_syntax_errors_stop_at_the_first():
    with pytest.raises(DiagnosticError) as exc:
        load_text("robot { }\nrobot { }\n")
    assert [d.code for d in exc.value.diagnostics] == ["E001"]


def test_check_returns_warnings_with_the_model():
    path = ROOT / "tests" / "cases" / "check" / "warn_shared_goal.des"
    model, diagnostics = check(str(path))
    assert model is not None and [d.code for d in diagnostics] == ["W002"]


def test_load_missing_file():
    with pytest.raises(DiagnosticError) as exc:
        load(str(ROOT / "specs" / "no_such_file.des"))
    assert exc.value.diagnostics[0].code == "E101"


def test_constants_reach_the_model():
    m = load_text("const N = 4\nconst CELLS = 1..3\nlookahead N\n")
    assert m.constants == (("N", 4),) and m.lookahead.n == 4


def test_mutex_forms():
    base = "warehouse { grid 3 x 2  storage 3 }\nrobot 1 { start 2 item 3 goal 6 }\n"
    cells = lambda rule: load_text(base + rule).mutex[0].cells  # noqa: E731
    assert cells("mutex cells except waiting delivery") is None
    assert cells("mutex cells") is None
    assert cells("mutex cells except 4") == frozenset({1, 2, 3, 5, 6})
    assert cells("mutex cells except waiting 4") == frozenset({1, 2, 3, 5, 6})
    assert cells("mutex cells 4..5 waiting") == frozenset({0, 4, 5})


def test_grammar_ships_and_is_lalr_without_conflicts(caplog):
    from lark import Lark, logger

    text = grammar_text()
    assert text == (ROOT / "grammar" / "des.lark").read_text(encoding="utf-8")
    logger.setLevel(logging.DEBUG)
    try:
        with caplog.at_level(logging.DEBUG, logger="lark"):
            Lark(text, parser="lalr", debug=True)
    finally:
        logger.setLevel(logging.WARNING)
    assert not [r for r in caplog.records if "conflict" in r.getMessage().lower()]
    assert {"robot", "north", "storage", "lookahead"} <= keywords()


def test_format_text_is_stable_on_a_messy_file():
    messy = "automaton A{events{11 a 10 b}states x y\ninitial x marked x\nx-11->y   y - b ->x}\n"
    once = format_text(messy)
    assert once == ("automaton A { events { 11 a  10 b }  states x y\n  initial x  marked x\n  x -11-> y  y -b-> x }\n")
    assert format_text(once) == once
    assert load_text(once) == load_text(messy)
