"""Fuzz the language front end with broken versions of every spec.

Tokens are deleted, inserted and swapped, and files truncated; whatever comes
out, checking it gives a model or our diagnostics (never another exception),
every diagnostic points inside the file it names, and whatever still parses
formats idempotently to a file with the same model and diagnostics.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from conftest import ROOT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lookahead_dsl.diagnostics import DiagnosticError, Span
from lookahead_dsl.semantics import check_text, load_text
from lookahead_dsl.syntax import format_text

SPECS = sorted((ROOT / "specs").glob("*.des"))
TOTAL_INPUTS = 2100  # across all specs, at least 2,000 as the issue asks
PER_SPEC = math.ceil(TOTAL_INPUTS / len(SPECS))
TOKEN = re.compile(r'"[^"\n]*"|#[^\n]*|[A-Za-z_][A-Za-z0-9_]*|[0-9]+(?:\.[0-9]+)?|\.\.|->|\S')
EXTRA = [
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    ",",
    "=",
    "..",
    "-",
    "->",
    ">",
    "x",
    "0",
    "99999",
    "-1",
    '"',
    "#",
    "robot",
    "at",
    "step",
    "include",
    '"x.des"',
    "const",
    "1.5",
    "\t",
    "\n",
    "é",
    "\x00",
]


def _tokens(text: str) -> list[str]:
    return TOKEN.findall(text)


POOL = sorted({t for s in SPECS for t in _tokens(s.read_text(encoding="utf-8"))} | set(EXTRA))


@st.composite
def mutated(draw, text: str) -> str:
    toks = _tokens(text)
    kind = draw(st.sampled_from(["delete", "insert", "swap", "truncate", "several"]))
    if kind == "truncate":
        return text[: draw(st.integers(0, len(text)))]
    for _ in range(draw(st.integers(1, 4)) if kind == "several" else 1):
        op = kind if kind != "several" else draw(st.sampled_from(["delete", "insert", "swap"]))
        i = draw(st.integers(0, max(len(toks) - 1, 0)))
        if op == "delete" and toks:
            del toks[i]
        elif op == "insert":
            toks.insert(i, draw(st.sampled_from(POOL)))
        elif op == "swap" and toks:
            j = draw(st.integers(0, len(toks) - 1))
            toks[i], toks[j] = toks[j], toks[i]
    sep = draw(st.sampled_from([" ", "\n", "  \n"]))
    return sep.join(t if not t.startswith("#") else t + "\n" for t in toks)


def _inside(span: Span, texts: dict[str, str]) -> bool:
    text = texts.get(span.file)
    if text is None:
        text = Path(span.file).read_text(encoding="utf-8", errors="replace")
    lines = text.splitlines() or [""]

    def ok(line: int, col: int) -> bool:
        return 1 <= line <= len(lines) and 1 <= col <= len(lines[line - 1]) + 1

    end_ok = (
        span.end_line == 0 or ok(span.end_line, span.end_col) and (span.end_line, span.end_col) >= (span.line, span.col)
    )
    return ok(span.line, span.col) and end_ok


def _formats_stably(source: str, name: str, model, diagnostics) -> None:
    """Whatever parses formats idempotently, to a text with the same meaning."""
    if any(d.code < "E100" for d in diagnostics):
        return
    once = format_text(source, name)
    assert format_text(once, name) == once, (source, once)
    model2, diagnostics2 = check_text(once, name)
    assert model2 == model
    assert [(d.code, d.message) for d in diagnostics2] == [(d.code, d.message) for d in diagnostics]


@pytest.mark.parametrize("spec", SPECS, ids=[s.stem for s in SPECS])
def test_broken_specs_give_only_our_diagnostics(spec):
    name = str(spec)  # absolute, so includes resolve wherever pytest runs
    text = spec.read_text(encoding="utf-8")

    @settings(
        max_examples=PER_SPEC,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
    @given(mutated(text))
    def run(source: str) -> None:
        model, diagnostics = check_text(source, name)
        assert model is not None or any(d.severity == "error" for d in diagnostics)
        for d in diagnostics:
            for span in [d.span] + [s for s, _ in d.notes]:
                assert span is not None and _inside(span, {name: source}), (d.render(), source)
        try:
            load_text(source, name)
        except DiagnosticError:
            pass
        _formats_stably(source, name, model, diagnostics)

    run()
