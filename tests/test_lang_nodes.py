"""The typed syntax nodes: one frozen, keyword-only dataclass per construct,
a builder for every grammar rule, and a loud failure when the grammar and
the builder disagree."""

from __future__ import annotations

import dataclasses
import typing

import pytest
from lark import Token
from lark import Tree as LarkTree
from lark.exceptions import VisitError

from lookahead_dsl.syntax import nodes, parse
from lookahead_dsl.syntax.grammar import lark_parser
from lookahead_dsl.syntax.tree import GrammarMismatch, ToNodes

NODE_CLASSES = [
    c
    for c in vars(nodes).values()
    if isinstance(c, type) and dataclasses.is_dataclass(c) and c.__module__ == nodes.__name__
]


def _rule_names() -> set[str]:
    """Every rule (or alias) that reaches the transformer: not inlined (`_x`, `?x` with one child)."""
    names = set()
    for rule in lark_parser().rules:
        origin = str(rule.origin.name)
        if rule.alias:
            names.add(str(rule.alias))
        elif not origin.startswith("_") and not rule.options.expand1:
            names.add(origin)
    return names


def test_every_rule_has_a_builder():
    missing = sorted(name for name in _rule_names() if not callable(getattr(ToNodes, name, None)))
    assert not missing, f"grammar rules without a ToNodes method: {missing}"
    assert {"robot", "mutex_robots", "lookahead", "task_item"} <= _rule_names()


@pytest.mark.parametrize("cls", NODE_CLASSES, ids=[c.__name__ for c in NODE_CLASSES])
def test_nodes_are_frozen_keyword_only_and_have_a_span(cls):
    params = cls.__dataclass_params__
    assert params.frozen, cls
    assert all(f.kw_only for f in dataclasses.fields(cls)), cls
    assert "span" in {f.name for f in dataclasses.fields(cls)}, cls


def test_every_statement_names_its_kind():
    statements = typing.get_args(nodes.Statement)
    assert len(statements) == 13
    kinds = {cls.kind for cls in statements}
    assert len(kinds) == len(statements)  # one kind word per statement class


def test_no_node_keeps_a_dict_of_fields():
    for cls in NODE_CLASSES:
        hints = typing.get_type_hints(cls)
        assert not any(typing.get_origin(h) is dict for h in hints.values()), cls


def test_a_child_the_builder_does_not_expect_breaks_loudly():
    at = dict(line=1, column=1, end_line=1, end_column=2, start_pos=0, end_pos=1)
    word = ToNodes("x.des")._word(Token("NAME", "north", **at))
    num = Token("INT", "1", **at)
    for tree, rule in (
        (LarkTree("offset", [word, num, None, None]), "offset"),  # one child too many
        (LarkTree("robot", [num, word]), "robot"),
    ):  # a child a robot body never has
        with pytest.raises(VisitError) as info:
            ToNodes("x.des").transform(tree)
        assert isinstance(info.value.orig_exc, GrammarMismatch)
        assert f"rule `{rule}`" in str(info.value.orig_exc)


def test_the_tree_of_a_file():
    tree = parse("robot 2 { start 7 goal 70 }\nmutex cells 4 5 robots 1 2\nlookahead 3 horizon seed 4\n")
    robot, mutex, line = tree.statements
    assert isinstance(robot, nodes.RobotStmt) and robot.id.literal == 2
    assert [(p.key, p.cell.value) for p in robot.items if isinstance(p, nodes.TaskPart)] == [("start", 7), ("goal", 70)]
    assert isinstance(mutex, nodes.MutexStmt) and not mutex.exclude
    assert mutex.robots is not None and [r.literal for r in mutex.robots] == [1, 2]
    assert isinstance(line, nodes.LookaheadStmt)
    assert [type(o).__name__ for o in line.options] == ["ReadingOption", "SeedOption"]
    assert parse("mutex cells 4").statements[0].robots is None


def _twin(cls: type) -> type:
    """``cls`` as a plain frozen dataclass, with the methods dataclasses generates."""
    fields = [(f.name, f.type, dataclasses.field(kw_only=True)) for f in dataclasses.fields(cls)]
    return dataclasses.make_dataclass(cls.__name__, fields, frozen=True)


def _nodes_of(value):
    if isinstance(value, tuple):
        for v in value:
            yield from _nodes_of(v)
    elif isinstance(value, nodes.Node):
        yield value
        for f in dataclasses.fields(value):
            yield from _nodes_of(getattr(value, f.name))


def test_nodes_compare_hash_and_print_as_generated_dataclasses_would():
    text = "robot 2 { start 7 goal 70 calibration { cell_mm 250 } }\nmutex cells 4 5 robots 1 2\n"
    first, again = parse(text).statements, parse(text).statements
    assert first == again and [hash(n) for n in first] == [hash(n) for n in again]
    seen = list(_nodes_of(tuple(first)))
    assert len({type(n) for n in seen}) >= 6
    for n in seen:
        twin = _twin(type(n))(**{f.name: getattr(n, f.name) for f in dataclasses.fields(n)})
        assert repr(n) == repr(twin).replace(f"types.{type(n).__name__}", type(n).__qualname__, 1)
        assert hash(n) == hash(twin)
        assert n != twin  # another class, however alike
        span = dataclasses.replace(n.span, col=n.span.col + 1)
        assert dataclasses.replace(n, span=span) != n
    robot = first[0]
    assert isinstance(robot, nodes.RobotStmt)
    block = next(i for i in robot.items if isinstance(i, nodes.CalibrationBlock))
    assert block != nodes.HostBlock(items=block.items, span=block.span)  # same fields, other kind
    with pytest.raises(dataclasses.FrozenInstanceError):
        block.items = ()  # type: ignore[misc]
