"""lark's parse tree -> the typed nodes of :mod:`.nodes`.

The parser builds a lark tree with ``propagate_positions=True``; the
:class:`ToNodes` transformer turns it into nodes in a separate pass (lark's
inline ``transformer=`` option would not see positions).  Each rule's
children are unpacked to exactly the shape the grammar gives them and each
child is checked for its type, so a grammar change that moves, adds or drops
a child raises :class:`GrammarMismatch` instead of building a wrong node.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from typing import Callable, Sequence, TypeVar

from lark import Token, Transformer, v_args
from lark.tree import Meta

from ..diagnostics import Span
from .grammar import token_span
from .nodes import (
    AdmitOption,
    Area,
    Arrive,
    AttitudeOption,
    AutomatonItem,
    AutomatonStmt,
    BlockCells,
    Blocked,
    CalibrationBlock,
    Call,
    Cell,
    ChangeStmt,
    ChoiceOption,
    CompositionStmt,
    ConstStmt,
    DecomposeOption,
    Delivery,
    EventList,
    EventNode,
    EventsBlock,
    Fail,
    Grid,
    GrowOption,
    GuardOption,
    HostBlock,
    IncludeStmt,
    InitialItem,
    LayoutBlock,
    LookaheadOption,
    LookaheadStmt,
    MarkedItem,
    Multiplier,
    MutexCell,
    MutexStmt,
    NameOption,
    Num,
    NumberOption,
    Offset,
    Oneway,
    Range,
    ReadingOption,
    RobotItem,
    RobotStmt,
    RobotToken,
    SchemeBlock,
    SeedOption,
    Setting,
    ShortestOption,
    SlackOption,
    State,
    StateList,
    Statement,
    StatesItem,
    Storage,
    TaskBlock,
    TaskKey,
    TaskPart,
    Transition,
    Waiting,
    WarehouseItem,
    WarehouseStmt,
    Word,
    WordOption,
)

T = TypeVar("T")
_Rule = Callable[["ToNodes", Meta, list[object]], T]


class GrammarMismatch(Exception):
    """A rule's children are not what the builder expects: the grammar changed."""


@dataclass
class Tree:
    """A parsed file: its statements and its comments."""

    file: str
    statements: list[Statement]
    comments: list[Token] = field(default_factory=list)
    tokens: int = 0  # tokens and comments read (they count toward the token limit)


_TRANSITION = re.compile(r"(\w+)[ \t]*-[ \t]*(\w+)[ \t]*->[ \t]*(\w+)")


def _mismatch(rule: str, what: str, got: object) -> GrammarMismatch:
    return GrammarMismatch(f"rule `{rule}`: expected {what}, got {got!r}")


def _as(kind: type[T], x: object, rule: str) -> T:
    """``x`` when it is a ``kind``; :class:`GrammarMismatch` otherwise."""
    if not isinstance(x, kind):
        raise _mismatch(rule, kind.__name__, x)
    return x


def _exactly(ch: Sequence[object], count: int, rule: str) -> Sequence[object]:
    """``ch`` when it has ``count`` children (lark's placeholders included)."""
    if len(ch) != count:
        raise _mismatch(rule, f"{count} children", ch)
    return ch


def _repeated(rest: Sequence[object]) -> Sequence[object]:
    """The children of ``[x ("," x)*]``: lark gives one ``None`` when absent."""
    return () if list(rest) == [None] else rest


def _unquote(token: Token) -> str:
    return str(token)[1:-1]


# -- one check per union of node types -------------------------------------------


def _warehouse_item(x: object) -> WarehouseItem:
    if isinstance(x, (Grid, Waiting, Delivery, Storage, Blocked, Oneway)):
        return x
    raise _mismatch("warehouse", "a warehouse item", x)


def _scheme_item(x: object) -> Offset | Multiplier:
    if isinstance(x, (Offset, Multiplier)):
        return x
    raise _mismatch("events", "an offset or multiplier", x)


def _robot_item(x: object) -> RobotItem:
    if isinstance(x, (TaskPart, TaskBlock, SchemeBlock, CalibrationBlock, RobotToken)):
        return x
    raise _mismatch("robot", "a robot item", x)


def _option(x: object) -> LookaheadOption:
    if isinstance(
        x,
        (
            AttitudeOption,
            ReadingOption,
            ShortestOption,
            SlackOption,
            ChoiceOption,
            SeedOption,
            DecomposeOption,
            GrowOption,
            GuardOption,
            AdmitOption,
        ),
    ):
        return x
    raise _mismatch("lookahead", "a lookahead option", x)


def _automaton_item(x: object) -> AutomatonItem:
    if isinstance(x, (EventsBlock, StatesItem, InitialItem, MarkedItem, Transition)):
        return x
    raise _mismatch("automaton", "an automaton item", x)


def _mutex_area(x: object) -> Area:
    if isinstance(x, Area):
        return x
    raise _mismatch("mutex", "an area", x)


# -- rules that differ only in what they build -------------------------------------


def _task_part(key: TaskKey) -> _Rule[TaskPart]:
    """``start|item|goal N``."""

    def build(self: ToNodes, meta: Meta, ch: list[object]) -> TaskPart:
        (cell,) = _exactly(ch, 1, key)
        return TaskPart(key=key, cell=self._num(cell), span=self._span(meta))

    return build


def _state_list(kind: type[StateList]) -> _Rule[StateList]:
    """``states``, ``initial``, ``marked``: a list of state names and ranges."""

    def build(self: ToNodes, meta: Meta, ch: list[object]) -> StateList:
        return kind(states=tuple(self._state(c) for c in ch), span=self._span(meta))

    return build


def _settings_block(
    kind: type[CalibrationBlock] | type[HostBlock] | type[LayoutBlock],
) -> _Rule[CalibrationBlock | HostBlock | LayoutBlock]:
    """``calibration``, ``host``, ``layout``: a block of settings."""

    def build(self: ToNodes, meta: Meta, ch: list[object]) -> CalibrationBlock | HostBlock | LayoutBlock:
        return kind(items=tuple(_as(Setting, c, kind.kind) for c in ch), span=self._span(meta))

    return build


def _numbered_option(kind: type[NumberOption]) -> _Rule[NumberOption]:
    """``slack K``, ``seed S``, ``grow M``, ``admit K``."""

    def build(self: ToNodes, meta: Meta, ch: list[object]) -> NumberOption:
        (value,) = _exactly(ch, 1, kind.key)
        return kind(value=self._num(value), span=self._span(meta))

    return build


def _named_option(kind: type[NameOption]) -> _Rule[NameOption]:
    """``choice NAME``, ``guard NAME``."""

    def build(self: ToNodes, meta: Meta, ch: list[object]) -> NameOption:
        (name,) = _exactly(ch, 1, kind.key)
        return kind(name=self._word(name), span=self._span(meta))

    return build


def _word_option(kind: type[WordOption]) -> _Rule[WordOption]:
    """``optimistic|conservative``, ``window|horizon``."""

    def build(self: ToNodes, meta: Meta, ch: list[object]) -> WordOption:
        (tok,) = _exactly(ch, 1, kind.group)
        word = self._word(tok)
        return kind(word=word, span=word.span)

    return build


@v_args(meta=True)
class ToNodes(Transformer):
    """lark tree -> :mod:`.nodes`, keeping every position."""

    def __init__(self, file: str):
        super().__init__(visit_tokens=False)
        self.file = file

    # -- positions and leaves --------------------------------------------------

    def _span(self, meta: Meta) -> Span:
        if getattr(meta, "empty", True):
            return Span(self.file, 1, 1, 1, 1)
        return Span(self.file, meta.line, meta.column, meta.end_line, meta.end_column)

    def _tspan(self, tok: Token) -> Span:
        return token_span(self.file, tok)

    def _word(self, x: object) -> Word:
        tok = _as(Token, x, "word")
        return Word(text=str(tok), span=self._tspan(tok))

    def _maybe_word(self, x: object, rule: str) -> Word | None:
        return None if x is None else _as(Word, x, rule)

    def _number(self, x: object) -> Num:
        tok = _as(Token, x, "number")
        return Num(value=int(tok), name=None, span=self._tspan(tok))

    def _num(self, x: object) -> Num:
        return self._number(x) if isinstance(x, Token) else _as(Num, x, "num")

    def _cell(self, x: object) -> Cell:
        return x if isinstance(x, Range) else self._num(x)

    def _cells(self, ch: Sequence[object]) -> tuple[Cell, ...]:
        return tuple(self._cell(c) for c in ch)

    # -- values ---------------------------------------------------------------

    def ref(self, meta: Meta, ch: list[object]) -> Num:
        (name,) = _exactly(ch, 1, "ref")
        tok = _as(Token, name, "ref")
        return Num(value=None, name=str(tok), span=self._tspan(tok))

    def range(self, meta: Meta, ch: list[object]) -> Range:
        lo, hi = _exactly(ch, 2, "range")
        return Range(lo=self._num(lo), hi=self._num(hi), span=self._span(meta))

    def _keyword(self, meta: Meta, ch: list[object]) -> Word:
        (tok,) = _exactly(ch, 1, "keyword")
        return self._word(tok)

    direction = control = fail_mode = kind = _keyword

    def area(self, meta: Meta, ch: list[object]) -> Area:
        word = self._keyword(meta, ch)
        return Area(name="waiting" if word.text == "waiting" else "delivery", span=word.span)

    def start(self, meta: Meta, ch: list[object]) -> list[Statement]:
        kinds = (
            IncludeStmt,
            ConstStmt,
            WarehouseStmt,
            SchemeBlock,
            RobotStmt,
            MutexStmt,
            LookaheadStmt,
            CalibrationBlock,
            HostBlock,
            LayoutBlock,
            ChangeStmt,
            AutomatonStmt,
            CompositionStmt,
        )
        out: list[Statement] = []
        for c in ch:
            if not isinstance(c, kinds):
                raise _mismatch("start", "a statement", c)
            out.append(c)
        return out

    # -- files and constants --------------------------------------------------

    def include(self, meta: Meta, ch: list[object]) -> IncludeStmt:
        (path,) = _exactly(ch, 1, "include")
        tok = _as(Token, path, "include")
        return IncludeStmt(path=_unquote(tok), path_span=self._tspan(tok), span=self._span(meta))

    def const(self, meta: Meta, ch: list[object]) -> ConstStmt:
        name, *cells = ch
        return ConstStmt(name=self._word(name), cells=self._cells(cells), span=self._span(meta))

    # -- warehouse ------------------------------------------------------------

    def warehouse(self, meta: Meta, ch: list[object]) -> WarehouseStmt:
        return WarehouseStmt(items=tuple(_warehouse_item(c) for c in ch), span=self._span(meta))

    def grid(self, meta: Meta, ch: list[object]) -> Grid:
        if len(ch) == 1:  # DIMENSIONS: "7x10"
            tok = _as(Token, ch[0], "grid")
            rows, cols = re.split(r"[ \t]*x[ \t]*", str(tok))
            at = self._tspan(tok)
            return Grid(
                rows=Num(value=int(rows), name=None, span=at),
                cols=Num(value=int(cols), name=None, span=at),
                span=self._span(meta),
            )
        rows_num, cols_num = _exactly(ch, 2, "grid")
        return Grid(rows=self._num(rows_num), cols=self._num(cols_num), span=self._span(meta))

    def waiting(self, meta: Meta, ch: list[object]) -> Waiting:
        (cell,) = _exactly(ch, 1, "waiting")
        return Waiting(cell=self._num(cell), span=self._span(meta))

    def delivery(self, meta: Meta, ch: list[object]) -> Delivery:
        (cell,) = _exactly(ch, 1, "delivery")
        return Delivery(cell=self._num(cell), span=self._span(meta))

    def storage(self, meta: Meta, ch: list[object]) -> Storage:
        *cells, entry = ch
        return Storage(cells=self._cells(cells), entry=self._maybe_word(entry, "storage"), span=self._span(meta))

    def blocked(self, meta: Meta, ch: list[object]) -> Blocked:
        return Blocked(cells=self._cells(ch), span=self._span(meta))

    def oneway(self, meta: Meta, ch: list[object]) -> Oneway:
        direction, *cells = ch
        return Oneway(direction=_as(Word, direction, "oneway"), cells=self._cells(cells), span=self._span(meta))

    def scheme(self, meta: Meta, ch: list[object]) -> SchemeBlock:
        return SchemeBlock(items=tuple(_scheme_item(c) for c in ch), span=self._span(meta))

    def offset(self, meta: Meta, ch: list[object]) -> Offset:
        direction, value, control = _exactly(ch, 3, "offset")
        return Offset(
            direction=_as(Word, direction, "offset"),
            value=self._num(value),
            control=self._maybe_word(control, "offset"),
            span=self._span(meta),
        )

    def multiplier(self, meta: Meta, ch: list[object]) -> Multiplier:
        (value,) = _exactly(ch, 1, "multiplier")
        return Multiplier(value=self._num(value), span=self._span(meta))

    # -- robots ---------------------------------------------------------------

    def robot(self, meta: Meta, ch: list[object]) -> RobotStmt:
        rid, *items = ch
        return RobotStmt(id=self._number(rid), items=tuple(_robot_item(c) for c in items), span=self._span(meta))

    task_start = _task_part("start")
    task_item = _task_part("item")
    task_goal = _task_part("goal")

    def task(self, meta: Meta, ch: list[object]) -> TaskBlock:
        return TaskBlock(items=tuple(_as(TaskPart, c, "task") for c in ch), span=self._span(meta))

    def token(self, meta: Meta, ch: list[object]) -> RobotToken:
        (value,) = _exactly(ch, 1, "token")
        return RobotToken(value=_unquote(_as(Token, value, "token")), span=self._span(meta))

    def setting(self, meta: Meta, ch: list[object]) -> Setting:
        key, value = _exactly(ch, 2, "setting")
        tok = _as(Token, value, "setting")
        span = self._span(meta)
        if tok.type == "INT":
            return Setting(
                key=self._word(key), value=int(tok), value_kind="int", value_span=self._tspan(tok), span=span
            )
        if tok.type == "FLOAT":
            return Setting(
                key=self._word(key), value=float(tok), value_kind="float", value_span=self._tspan(tok), span=span
            )
        if tok.type == "NAME":
            return Setting(
                key=self._word(key), value=str(tok), value_kind="name", value_span=self._tspan(tok), span=span
            )
        if tok.type == "STRING":
            return Setting(
                key=self._word(key), value=_unquote(tok), value_kind="string", value_span=self._tspan(tok), span=span
            )
        raise _mismatch("setting", "INT, FLOAT, NAME or STRING", tok)

    calibration = _settings_block(CalibrationBlock)
    host = _settings_block(HostBlock)
    layout = _settings_block(LayoutBlock)

    # -- rules and settings ---------------------------------------------------

    def mutex(self, meta: Meta, ch: list[object]) -> MutexStmt:
        name, cells, robots = _exactly(ch, 3, "mutex")
        listed = _as(_MutexCells, cells, "mutex")
        return MutexStmt(
            name=None if name is None else self._word(name),
            exclude=listed.exclude,
            cells=listed.cells,
            robots=None if robots is None else _as(_Robots, robots, "mutex").ids,
            span=self._span(meta),
        )

    def mutex_zone(self, meta: Meta, ch: list[object]) -> MutexStmt:
        name, cells, capacity, robots = _exactly(ch, 4, "mutex")
        stmt = self.mutex(meta, [name, cells, robots])
        return replace(stmt, capacity=_as(Num, capacity, "mutex"))

    def mutex_capacity(self, meta: Meta, ch: list[object]) -> Num:
        (k,) = _exactly(ch, 1, "capacity")
        return self._num(k)

    def _mutex_cells(self, ch: Sequence[object]) -> tuple[MutexCell, ...]:
        return tuple(self._cell(c) if not isinstance(c, Area) else _mutex_area(c) for c in ch)

    def mutex_except(self, meta: Meta, ch: list[object]) -> _MutexCells:
        return _MutexCells(True, self._mutex_cells(ch))

    def mutex_only(self, meta: Meta, ch: list[object]) -> _MutexCells:
        return _MutexCells(False, self._mutex_cells(ch))

    def mutex_robots(self, meta: Meta, ch: list[object]) -> _Robots:
        return _Robots(tuple(self._number(c) for c in ch))

    def lookahead(self, meta: Meta, ch: list[object]) -> LookaheadStmt:
        n, *options = ch
        return LookaheadStmt(n=self._num(n), options=tuple(_option(o) for o in options), span=self._span(meta))

    attitude = _word_option(AttitudeOption)
    reading = _word_option(ReadingOption)
    slack = _numbered_option(SlackOption)
    seed = _numbered_option(SeedOption)
    grow = _numbered_option(GrowOption)
    admit = _numbered_option(AdmitOption)
    choice = _named_option(ChoiceOption)
    guard = _named_option(GuardOption)

    def shortest(self, meta: Meta, ch: list[object]) -> ShortestOption:
        _exactly(ch, 0, "shortest")
        return ShortestOption(span=self._span(meta))

    def decompose(self, meta: Meta, ch: list[object]) -> DecomposeOption:
        (word,) = _exactly(ch, 1, "decompose")
        return DecomposeOption(span=self._word(word).span)

    # -- changes --------------------------------------------------------------

    def change(self, meta: Meta, ch: list[object]) -> ChangeStmt:
        step, what = _exactly(ch, 2, "change")
        if not isinstance(what, (Arrive, Fail, BlockCells)):
            raise _mismatch("change", "an arrival, failure or block", what)
        return ChangeStmt(step=self._num(step), what=what, span=self._span(meta))

    def arrive(self, meta: Meta, ch: list[object]) -> Arrive:
        rid, *items = ch
        return Arrive(id=self._number(rid), items=tuple(_robot_item(c) for c in items), span=self._span(meta))

    def fail(self, meta: Meta, ch: list[object]) -> Fail:
        rid, mode = _exactly(ch, 2, "fail")
        return Fail(id=self._number(rid), mode=self._maybe_word(mode, "fail"), span=self._span(meta))

    def block(self, meta: Meta, ch: list[object]) -> BlockCells:
        return BlockCells(cells=self._cells(ch), span=self._span(meta))

    # -- automata -------------------------------------------------------------

    def automaton(self, meta: Meta, ch: list[object]) -> AutomatonStmt:
        name, *items = ch
        found = tuple(self._transition(t) if isinstance(t, Token) else _automaton_item(t) for t in items)
        return AutomatonStmt(name=self._word(name), items=found, span=self._span(meta))

    def loaded(self, meta: Meta, ch: list[object]) -> AutomatonStmt:
        name, path = _exactly(ch, 2, "loaded")
        tok = _as(Token, path, "loaded")
        return AutomatonStmt(
            name=self._word(name), items=(), span=self._span(meta), path=_unquote(tok), path_span=self._tspan(tok)
        )

    def _transition(self, tok: Token) -> Transition:
        m = _TRANSITION.fullmatch(str(tok))
        if m is None:
            raise _mismatch("automaton", "a transition", tok)
        whole = self._tspan(tok)
        parts = []
        for g in (1, 2, 3):
            col = whole.col + m.start(g)
            parts.append(
                Word(text=m.group(g), span=Span(self.file, whole.line, col, whole.line, col + len(m.group(g))))
            )
        return Transition(source=parts[0], event=parts[1], target=parts[2], span=whole)

    def events(self, meta: Meta, ch: list[object]) -> EventsBlock:
        return EventsBlock(items=tuple(_as(EventNode, c, "events") for c in ch), span=self._span(meta))

    def event(self, meta: Meta, ch: list[object]) -> EventNode:
        label, name, control = _exactly(ch, 3, "event")
        tok = _as(Token, label, "event")
        return EventNode(
            label=int(tok),
            label_span=self._tspan(tok),
            name=None if name is None else self._word(name),
            control=self._maybe_word(control, "event"),
            span=self._span(meta),
        )

    states = _state_list(StatesItem)
    initial = _state_list(InitialItem)
    marked = _state_list(MarkedItem)

    def _state(self, x: object) -> State:
        return x if isinstance(x, Range) else self._word(x)

    def state_range(self, meta: Meta, ch: list[object]) -> Range:
        lo, hi = _exactly(ch, 2, "state_range")
        return Range(lo=self._number(lo), hi=self._number(hi), span=self._span(meta))

    def derived(self, meta: Meta, ch: list[object]) -> CompositionStmt:
        name, call = _exactly(ch, 2, "derived")
        span = self._span(meta)
        return CompositionStmt(
            role=Word(text="automaton", span=span), name=self._word(name), call=_as(Call, call, "derived"), span=span
        )

    def composition(self, meta: Meta, ch: list[object]) -> CompositionStmt:
        role, name, call = _exactly(ch, 3, "composition")
        return CompositionStmt(
            role=_as(Word, role, "composition"),
            name=self._word(name),
            call=_as(Call, call, "composition"),
            span=self._span(meta),
        )

    def call(self, meta: Meta, ch: list[object]) -> Call:
        op, *args = ch
        found = tuple(a if isinstance(a, EventList) else self._word(a) for a in _repeated(args))
        return Call(op=self._word(op), args=found, span=self._span(meta))

    def event_list(self, meta: Meta, ch: list[object]) -> EventList:
        found = tuple(a if isinstance(a, Range) else self._word(a) for a in _repeated(ch))
        return EventList(events=found, span=self._span(meta))

    event_range = state_range


@dataclass(frozen=True)
class _MutexCells:
    """What ``mutex_except`` and ``mutex_only`` hand to ``mutex``."""

    exclude: bool
    cells: tuple[MutexCell, ...]


@dataclass(frozen=True)
class _Robots:
    """What ``mutex_robots`` hands to ``mutex``."""

    ids: tuple[Num, ...]
