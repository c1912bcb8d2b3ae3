"""Messages that point at the cause: an unclosed block, a missing include,
every problem of ``--at``, the conservative attitude's halt said once.

The exact texts are golden (tests/cases/check/ for the language's,
tests/cases/messages/ for ``run``'s); the tests here check each against an
independent fact: the `}` the message asks for makes the file parse, the
path it names is the one the include resolves to, each problem it lists is
one that entry alone gives.
"""

from __future__ import annotations

import os
import re

import pytest
from conftest import ROOT, check_golden

from lookahead_dsl import api
from lookahead_dsl.cli import main
from lookahead_dsl.diagnostics import DiagnosticError

CASES = ROOT / "tests" / "cases"
MESSAGES = CASES / "messages"
UNCLOSED = ["syntax_unclosed_block", "syntax_unclosed_inner_block", "syntax_end_of_file"]


@pytest.mark.parametrize("case", UNCLOSED)
def test_the_brace_the_message_asks_for_makes_the_file_parse(case):
    path = CASES / "check" / f"{case}.des"
    text = path.read_text(encoding="utf-8")
    with pytest.raises(DiagnosticError) as err:
        api.load_text(text, case)
    (d,) = err.value.diagnostics
    ((note_span, note),) = d.notes
    assert note == "the block opened here is not closed"
    lines = text.splitlines()
    opened = lines[note_span.line - 1][note_span.col - 1 : note_span.end_col - 1]
    assert opened.endswith("{") and opened.split()[0] in d.message  # the note is the block's opening
    line = re.search(r"before line (\d+)", d.hint)
    at = int(line.group(1)) - 1 if line else len(lines)  # the hint: before that line, or at the end
    fixed = "\n".join(lines[:at] + ["}"] + lines[at:]) + "\n"
    try:
        api.load_text(fixed, case)
    except DiagnosticError as exc:  # the syntax is right now; the rest of the spec may still be wrong
        assert not [x for x in exc.diagnostics if x.code.startswith("E0")], exc


def test_a_missing_include_names_its_resolved_path_and_stops_there(tmp_path):
    (tmp_path / "sub").mkdir()
    spec = tmp_path / "sub" / "fleet.des"
    spec.write_text('include "../lib/plan.des"\n\nrobot 4 { start 10  item 35  goal 65 }\n', encoding="utf-8")
    model, diagnostics = api.check(str(spec))
    assert model is None and [d.code for d in diagnostics] == ["E102"]  # no E207 for the missing warehouse
    expected = os.path.abspath(os.path.join(tmp_path, "sub", "..", "lib", "plan.des"))
    assert diagnostics[0].message == f"cannot find `../lib/plan.des`: there is no {expected}"
    (tmp_path / "lib").mkdir()  # the path it named is the one read: create it and the check goes on
    (tmp_path / "lib" / "plan.des").write_text("events { north 1 east 3 south 5 west 7 }\n", encoding="utf-8")
    _, diagnostics = api.check(str(spec))
    assert [d.code for d in diagnostics] == ["E207"]


def _run(argv, capsys) -> tuple[int, str, str]:
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        status = main(argv)
    finally:
        os.chdir(cwd)
    out = capsys.readouterr()
    return status, out.out, out.err


def test_every_problem_of_at_is_reported(capsys, update_golden):
    status, _, err = _run(["run", "specs/paper_case_study.des", "--at", "99,foo"], capsys)
    assert status == 2
    check_golden(MESSAGES / "run_at_problems.err", err, update_golden)
    listed = [line.strip() for line in err.splitlines()[1:]]
    sup = api.OnlineSupervisor(api.load(str(ROOT / "specs" / "paper_case_study.des")))
    alone = []  # each entry on its own (the others right) gives the problem listed for it
    for entries in (["99", "4", "1"], ["7", "foo", "1"]):
        with pytest.raises(ValueError) as exc:
            sup.state_at(entries)
        alone.append(str(exc.value))
    assert listed == ["expected 3 cells (robots 1, 2, 3), got 2", *alone]


def test_the_conservative_halt_is_said_once(capsys, update_golden):
    status, out, _ = _run(["run", "specs/paper_case_study.des", "--attitude", "conservative", "--no-timing"], capsys)
    assert status == 1
    check_golden(MESSAGES / "run_conservative_halt.out", out, update_golden)
    assert out.count("with the conservative attitude") == 1
    sup = api.OnlineSupervisor(api.load(str(ROOT / "specs" / "paper_case_study.des")), attitude="conservative")
    d = sup.decide(sup.initial_state())
    empty = [g for g in d.supervisors if g.size == 0]
    assert len(empty) == 2 and "{1, 2} and {3}" in d.reason  # both groups named, as synthesized
    assert {tuple(sorted(g.robots)) for g in empty} == {(1, 2), (3,)}
