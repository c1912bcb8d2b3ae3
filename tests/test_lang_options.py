"""The grammar's spelled options and the Literal types of semantics/options.py agree,
and every other list of them is the same object, not a copy."""

from __future__ import annotations

import typing

import pytest

from lookahead_dsl.semantics import model, options
from lookahead_dsl.syntax.grammar import lark_parser

# grammar rule -> the option values it must spell
SPELLED = {
    "attitude": options.ATTITUDES,
    "reading": options.READINGS,
    "direction": options.DIRECTIONS,
    "fail_mode": options.FAIL_MODES,
    "control": options.CONTROLS,
    "area": options.AREAS,
    # `automaton NAME = op(...)` is the fourth role, written by its own rule (`derived`)
    "kind": tuple(r for r in options.ROLES if r != "automaton"),
}


def _spelled(rule: str) -> set[str]:
    """The keywords of ``!rule: "a" | "b" | ...``."""
    parser = lark_parser()
    patterns = {t.name: t.pattern.value for t in parser.terminals}
    words = set()
    for r in parser.rules:
        if str(r.origin.name) == rule:
            assert len(r.expansion) == 1, f"{rule}: an alternative of more than one keyword"
            words.add(patterns[r.expansion[0].name])
    return words


@pytest.mark.parametrize("rule", sorted(SPELLED))
def test_the_grammar_spells_exactly_the_options(rule):
    assert _spelled(rule) == set(SPELLED[rule])


def test_path_modes_are_the_aliases_of_the_path_rule():
    aliases = {str(r.alias) for r in lark_parser().rules if str(r.origin.name) == "path"}
    assert aliases == set(options.PATH_MODES)


def test_named_options_are_free_names_in_the_grammar():
    """`choice NAME`, `guard NAME`: checked in semantics (E403, E404) against the types."""
    parser = lark_parser()
    for rule in ("choice", "guard"):
        (found,) = [r for r in parser.rules if str(r.origin.name) == rule]
        assert [s.name for s in found.expansion][-1] == "NAME"


def test_the_lists_are_derived_from_the_types():
    assert typing.get_args(options.Choice) == options.CHOICES
    assert typing.get_args(options.Guard) == options.GUARDS
    assert model.DIRECTIONS is options.DIRECTIONS


def test_the_model_is_typed_with_the_options():
    hints = typing.get_type_hints(model.Lookahead)
    assert hints["attitude"] == options.Attitude and hints["reading"] == options.Reading
    assert hints["choice"] == options.Choice and hints["guard"] == options.Guard
    assert typing.get_type_hints(model.Host)["transport"] == options.Transport
    assert typing.get_type_hints(model.Change)["mode"] == options.FailMode


def test_the_checks_and_the_command_line_use_the_same_lists():
    from lookahead_dsl.cli import parser
    from lookahead_dsl.online.policy import ChoicePolicy
    from lookahead_dsl.semantics import settings

    run = parser()._subparsers._group_actions[0].choices["run"]
    choices = {a.dest: tuple(a.choices) for a in run._actions if a.choices}
    assert choices == {
        "attitude": options.ATTITUDES,
        "reading": options.READINGS,
        "choice": options.CHOICES,
        "guard": options.GUARDS,
    }
    assert settings.HOST["transport"].choices is options.TRANSPORTS
    for name in options.CHOICES:
        assert ChoicePolicy(name).name == name
    with pytest.raises(ValueError, match="choose from smallest, largest, random, progress"):
        ChoicePolicy("fastest")


def test_every_reading_is_one_the_supervisor_decides_by():
    """A reading the grammar spells is one ``Settings`` takes and ``decide`` answers
    (``local`` included: local supervisors, online/modular.py)."""
    from lookahead_dsl.online import OnlineSupervisor, Settings
    from tests.case_study import case_study

    assert "local" in options.READINGS
    for reading in options.READINGS:
        assert Settings.of(reading=reading).reading == reading
        sup = OnlineSupervisor(case_study(), reading=reading)
        assert sup.decide(sup.initial_state()).enabled == (15, 25, 35)
