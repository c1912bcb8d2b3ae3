"""The syntax tree of a ``.des`` file: plain nodes with positions.

The parser builds a lark tree with ``propagate_positions=True``; the
:class:`ToNodes` transformer turns it into these nodes in a separate pass
(lark's inline ``transformer=`` option would not see positions).  Nothing
here checks meaning: that is :mod:`lookahead_dsl.semantics`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Callable, Union

from lark import Token, Transformer, v_args

from ..diagnostics import Span
from .grammar import token_span


@dataclass
class Num:
    """A number written out (``value``) or the name of a constant (``name``)."""

    value: int | None
    name: str | None
    span: Span

    @property
    def literal(self) -> int:
        """The value of a number the grammar only lets be written out.

        Robot numbers, event labels and state ranges are ``INT`` in the
        grammar, never a constant's name.
        """
        assert self.value is not None, f"{self.span}: `{self.name}` where the grammar allows only a number"
        return self.value


@dataclass
class Range:
    lo: Num
    hi: Num
    span: Span


@dataclass
class Area:
    """``waiting`` or ``delivery``, where a mutex rule lists cells."""

    name: str
    span: Span


Cell = Union[Num, Range, Area]


@dataclass
class Word:
    """A keyword or name with its position (a direction, an option, ...)."""

    text: str
    span: Span


@dataclass
class Item:
    """``key args...`` inside a block: ``grid``, ``storage``, ``start``, ..."""

    key: str
    args: list[Any]
    span: Span


@dataclass
class Block:
    """A braced block: ``warehouse``, ``events``, ``task``, ``calibration``..."""

    kind: str
    items: list[Any]
    span: Span


@dataclass
class Setting:
    """``name value`` in a calibration, host or layout block."""

    key: Word
    value: int | float | str
    value_kind: str  # "int", "float", "name", "string"
    value_span: Span
    span: Span


@dataclass
class Statement:
    """A top-level statement; ``fields`` depends on ``kind``."""

    kind: str
    fields: dict[str, Any]
    span: Span


@dataclass
class Transition:
    source: Word
    event: Word
    target: Word
    span: Span


@dataclass
class EventNode:
    label: int
    label_span: Span
    name: Word | None
    control: Word | None
    span: Span


@dataclass
class Call:
    op: Word
    args: list[Any]  # Word (an automaton) or EventList
    span: Span


@dataclass
class EventList:
    items: list[Any]  # Word (name or number) or Range of Num
    span: Span


@dataclass
class Tree:
    """A parsed file: its statements and its comments."""

    file: str
    statements: list[Statement]
    comments: list[Token] = field(default_factory=list)
    tokens: int = 0  # tokens and comments read (they count toward the token limit)


_TRANSITION = re.compile(r"(\w+)[ \t]*-[ \t]*(\w+)[ \t]*->[ \t]*(\w+)")


def _unquote(token: Token) -> str:
    return str(token)[1:-1]


# The rules that differ only in their key share a builder; these make them
# (methods of ToNodes once assigned in its body).
_Rule = Callable[["ToNodes", Any, list[Any]], Any]


def _single(key: str) -> _Rule:
    """``key N``: an item with one number or constant."""

    def build(self: ToNodes, meta: Any, ch: list[Any]) -> Item:
        return Item(key, [self._num(ch[0])], self._span(meta))

    return build


def _settings(kind: str) -> _Rule:
    """A block of settings (``calibration``, ``host``, ``layout``)."""

    def build(self: ToNodes, meta: Any, ch: list[Any]) -> Block:
        return Block(kind, list(ch), self._span(meta))

    return build


def _states(key: str) -> _Rule:
    """``states``, ``initial``, ``marked``: an item of state names and ranges."""

    def build(self: ToNodes, meta: Any, ch: list[Any]) -> Item:
        return Item(key, [self._state(c) for c in ch], self._span(meta))

    return build


@v_args(meta=True)
class ToNodes(Transformer):
    """lark tree -> :class:`Statement` nodes, keeping every position."""

    def __init__(self, file: str):
        super().__init__(visit_tokens=False)
        self.file = file

    # -- positions ------------------------------------------------------------

    def _span(self, meta) -> Span:
        if getattr(meta, "empty", True):
            return Span(self.file, 1, 1, 1, 1)
        return Span(self.file, meta.line, meta.column, meta.end_line, meta.end_column)

    def _tspan(self, tok: Token) -> Span:
        return token_span(self.file, tok)

    def _word(self, tok: Token) -> Word:
        return Word(str(tok), self._tspan(tok))

    def _number(self, tok: Token) -> Num:
        return Num(int(tok), None, self._tspan(tok))

    def _num(self, x) -> Any:
        return self._number(x) if isinstance(x, Token) else x

    # -- values ---------------------------------------------------------------

    def ref(self, meta, ch):
        return Num(None, str(ch[0]), self._tspan(ch[0]))

    def range(self, meta, ch):
        return Range(self._num(ch[0]), self._num(ch[1]), self._span(meta))

    def direction(self, meta, ch):
        return self._word(ch[0])

    def area(self, meta, ch):
        return Area(str(ch[0]), self._tspan(ch[0]))

    attitude = reading = decompose = control = fail_mode = kind = direction

    def _stmt(self, stmt_kind, meta, **fields):
        return Statement(stmt_kind, fields, self._span(meta))

    def start(self, meta, ch):
        # Blocks that also occur inside a robot (events, calibration) become
        # statements only at the top level.
        return [Statement(c.kind, {"block": c}, c.span) if isinstance(c, Block) else c for c in ch]

    # -- files and constants --------------------------------------------------

    def include(self, meta, ch):
        return self._stmt("include", meta, path=_unquote(ch[0]), path_span=self._tspan(ch[0]))

    def const(self, meta, ch):
        return self._stmt("const", meta, name=self._word(ch[0]), cells=[self._num(c) for c in ch[1:]])

    # -- warehouse ------------------------------------------------------------

    def warehouse(self, meta, ch):
        return self._stmt("warehouse", meta, block=Block("warehouse", list(ch), self._span(meta)))

    def grid(self, meta, ch):
        if len(ch) == 1:  # DIMENSIONS: "7x10"
            tok = ch[0]
            rows, cols = re.split(r"[ \t]*x[ \t]*", str(tok))
            sp = self._tspan(tok)
            return Item("grid", [Num(int(rows), None, sp), Num(int(cols), None, sp)], self._span(meta))
        return Item("grid", [self._num(ch[0]), self._num(ch[1])], self._span(meta))

    waiting = _single("waiting")
    delivery = _single("delivery")
    multiplier = _single("multiplier")
    task_start = _single("start")
    task_item = _single("item")
    task_goal = _single("goal")
    seed = _single("seed")
    slack = _single("slack")
    grow = _single("grow")

    def storage(self, meta, ch):
        return Item("storage", [[self._num(c) for c in ch[:-1]], ch[-1]], self._span(meta))

    def blocked(self, meta, ch):
        return Item("blocked", [[self._num(c) for c in ch]], self._span(meta))

    def scheme(self, meta, ch):
        return Block("events", list(ch), self._span(meta))

    def offset(self, meta, ch):
        return Item("offset", [ch[0], self._num(ch[1]), ch[2]], self._span(meta))

    # -- robots ---------------------------------------------------------------

    def robot(self, meta, ch):
        block = Block("robot", list(ch[1:]), self._span(meta))
        return self._stmt("robot", meta, id=self._number(ch[0]), block=block)

    def task(self, meta, ch):
        return Block("task", list(ch), self._span(meta))

    def token(self, meta, ch):
        return Item("token", [_unquote(ch[0])], self._span(meta))

    def setting(self, meta, ch):
        tok = ch[1]
        kind = {"INT": "int", "FLOAT": "float", "NAME": "name", "STRING": "string"}[tok.type]
        convert: dict[str, Callable[[Token], int | float | str]] = {
            "int": int, "float": float, "name": str, "string": _unquote
        }
        value = convert[kind](tok)
        return Setting(self._word(ch[0]), value, kind, self._tspan(tok), self._span(meta))

    calibration = _settings("calibration")
    host = _settings("host")
    layout = _settings("layout")

    # -- rules and settings ---------------------------------------------------

    def mutex(self, meta, ch):
        name = self._word(ch[0]) if ch[0] is not None else None
        exclude, cells = ch[1]
        robots = [self._number(t) for t in ch[2:] if t is not None]
        return self._stmt(
            "mutex", meta, name=name, exclude=exclude, cells=cells,
            robots=robots if ch[2:] and ch[2] is not None else None,
        )

    def mutex_except(self, meta, ch):
        return True, [self._num(c) for c in ch]

    def mutex_only(self, meta, ch):
        return False, [self._num(c) for c in ch]

    def lookahead(self, meta, ch):
        return self._stmt("lookahead", meta, n=self._num(ch[0]), options=list(ch[1:]))

    def shortest(self, meta, ch):
        return Item("shortest", [], self._span(meta))

    def choice(self, meta, ch):
        return Item("choice", [self._word(ch[0])], self._span(meta))

    def guard(self, meta, ch):
        return Item("guard", [self._word(ch[0])], self._span(meta))

    # -- changes --------------------------------------------------------------

    def change(self, meta, ch):
        return self._stmt("change", meta, step=self._num(ch[0]), what=ch[1])

    def arrive(self, meta, ch):
        return Item("arrive", [self._number(ch[0]), Block("robot", list(ch[1:]), self._span(meta))],
                    self._span(meta))

    def fail(self, meta, ch):
        return Item("fail", [self._number(ch[0]), ch[1]], self._span(meta))

    def block(self, meta, ch):
        return Item("block", [[self._num(c) for c in ch]], self._span(meta))

    # -- automata -------------------------------------------------------------

    def automaton(self, meta, ch):
        items = [self._transition(t) if isinstance(t, Token) else t for t in ch[1:]]
        return self._stmt("automaton", meta, name=self._word(ch[0]),
                          block=Block("automaton", items, self._span(meta)))

    def _transition(self, tok: Token) -> Transition:
        m = _TRANSITION.fullmatch(str(tok))
        assert m is not None
        whole = self._tspan(tok)
        parts = []
        for g in (1, 2, 3):
            col = whole.col + m.start(g)
            parts.append(Word(m.group(g), Span(self.file, whole.line, col, whole.line, col + len(m.group(g)))))
        return Transition(parts[0], parts[1], parts[2], whole)

    def events(self, meta, ch):
        return Block("automaton-events", list(ch), self._span(meta))

    def event(self, meta, ch):
        name = self._word(ch[1]) if ch[1] is not None else None
        return EventNode(int(ch[0]), self._tspan(ch[0]), name, ch[2], self._span(meta))

    states = _states("states")
    initial = _states("initial")
    marked = _states("marked")

    def _state(self, x):
        return self._word(x) if isinstance(x, Token) else x

    def state_range(self, meta, ch):
        return Range(self._number(ch[0]), self._number(ch[1]), self._span(meta))

    def derived(self, meta, ch):
        return self._stmt("composition", meta, kind=Word("automaton", self._span(meta)),
                          name=self._word(ch[0]), call=ch[1])

    def composition(self, meta, ch):
        return self._stmt("composition", meta, kind=ch[0], name=self._word(ch[1]), call=ch[2])

    def call(self, meta, ch):
        args = [self._word(a) if isinstance(a, Token) else a for a in ch[1:] if a is not None]
        return Call(self._word(ch[0]), args, self._span(meta))

    def event_list(self, meta, ch):
        items = [self._word(a) if isinstance(a, Token) else a for a in ch if a is not None]
        return EventList(items, self._span(meta))

    def event_range(self, meta, ch):
        return Range(self._number(ch[0]), self._number(ch[1]), self._span(meta))
