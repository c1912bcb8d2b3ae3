"""The syntax tree of a ``.des`` file: one frozen dataclass per construct.

Every node has declared, typed fields and a ``span``; nodes are built by
keyword only (``kw_only``), so a field added, renamed or dropped breaks the
builder (:mod:`.tree`) and every reader loudly, and mypy checks each reader.
A field named ``items`` holds the items of a braced block (or a statement's
body): the formatter lines those up.  Nothing here checks meaning: that is
:mod:`lookahead_dsl.semantics`.

Statements carry a class-level ``kind`` (``"robot"``, ``"warehouse"``...)
that diagnostics name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

from ..diagnostics import Span

# -- values -------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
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


@dataclass(frozen=True, kw_only=True)
class Range:
    lo: Num
    hi: Num
    span: Span


@dataclass(frozen=True, kw_only=True)
class Area:
    """``waiting`` or ``delivery``, where a mutex rule lists cells."""

    name: Literal["waiting", "delivery"]
    span: Span


@dataclass(frozen=True, kw_only=True)
class Word:
    """A keyword or name with its position (a direction, an option, ...)."""

    text: str
    span: Span


Cell = Num | Range
MutexCell = Num | Range | Area

# -- the warehouse --------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class Grid:
    """``grid ROWS x COLUMNS``."""

    rows: Num
    cols: Num
    span: Span


@dataclass(frozen=True, kw_only=True)
class Waiting:
    cell: Num
    span: Span


@dataclass(frozen=True, kw_only=True)
class Delivery:
    cell: Num
    span: Span


@dataclass(frozen=True, kw_only=True)
class Storage:
    """``storage CELLS [from SIDE]``."""

    cells: tuple[Cell, ...]
    entry: Word | None
    span: Span


@dataclass(frozen=True, kw_only=True)
class Blocked:
    cells: tuple[Cell, ...]
    span: Span


WarehouseItem = Grid | Waiting | Delivery | Storage | Blocked


@dataclass(frozen=True, kw_only=True)
class WarehouseStmt:
    kind: ClassVar[str] = "warehouse"
    items: tuple[WarehouseItem, ...]
    span: Span


# -- the event scheme -------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class Offset:
    """``north 1 [controllable|uncontrollable]`` in an ``events { ... }`` block."""

    direction: Word
    value: Num
    control: Word | None
    span: Span


@dataclass(frozen=True, kw_only=True)
class Multiplier:
    value: Num
    span: Span


@dataclass(frozen=True, kw_only=True)
class SchemeBlock:
    """``events { north 1 east 3 ... [multiplier 10] }``, at the top or in a robot."""

    kind: ClassVar[str] = "events"
    items: tuple[Offset | Multiplier, ...]
    span: Span


# -- settings blocks --------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class Setting:
    """``name value`` in a calibration, host or layout block."""

    key: Word
    value: int | float | str
    value_kind: Literal["int", "float", "name", "string"]
    value_span: Span
    span: Span


@dataclass(frozen=True, kw_only=True)
class SettingsBlock:
    """A block of ``name value`` settings; ``kind`` picks its schema."""

    kind: ClassVar[Literal["calibration", "host", "layout"]]
    items: tuple[Setting, ...]
    span: Span


class CalibrationBlock(SettingsBlock):
    kind: ClassVar[Literal["calibration", "host", "layout"]] = "calibration"


class HostBlock(SettingsBlock):
    kind: ClassVar[Literal["calibration", "host", "layout"]] = "host"


class LayoutBlock(SettingsBlock):
    kind: ClassVar[Literal["calibration", "host", "layout"]] = "layout"


# -- robots -------------------------------------------------------------------------

TaskKey = Literal["start", "item", "goal"]


@dataclass(frozen=True, kw_only=True)
class TaskPart:
    """``start CELL``, ``item CELL`` or ``goal CELL``."""

    key: TaskKey
    cell: Num
    span: Span


@dataclass(frozen=True, kw_only=True)
class TaskBlock:
    """``task { start .. [item ..] goal .. }``."""

    items: tuple[TaskPart, ...]
    span: Span


@dataclass(frozen=True, kw_only=True)
class RobotToken:
    """``token "..."``: the robot's secret for the permit server."""

    value: str
    span: Span


RobotItem = TaskPart | TaskBlock | SchemeBlock | CalibrationBlock | RobotToken


@dataclass(frozen=True, kw_only=True)
class RobotStmt:
    """``robot N { ... }``."""

    kind: ClassVar[str] = "robot"
    id: Num
    items: tuple[RobotItem, ...]
    span: Span


# -- mutual exclusion -----------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class MutexStmt:
    """``mutex [NAME] cells [except] CELLS [robots IDS]`` (``capacity`` None),
    or ``mutex [NAME] zone [except] CELLS capacity K [robots IDS]``."""

    kind: ClassVar[str] = "mutex"
    name: Word | None
    exclude: bool
    cells: tuple[MutexCell, ...]
    robots: tuple[Num, ...] | None
    span: Span
    capacity: Num | None = None


# -- the lookahead line -----------------------------------------------------------------
# Each option belongs to a ``group``: two options of one group conflict.  The
# four shapes of option are base classes; each option is one subclass (the
# subclasses add no fields, so they need no decorator of their own).


@dataclass(frozen=True, kw_only=True)
class WordOption:
    """An option that is one keyword of its group (``optimistic``, ``horizon``)."""

    group: ClassVar[str]
    word: Word
    span: Span

    @property
    def key(self) -> str:
        return self.word.text


@dataclass(frozen=True, kw_only=True)
class FlagOption:
    """An option that is its keyword alone (``shortest``, ``decompose``)."""

    group: ClassVar[str]
    key: ClassVar[str]
    span: Span


@dataclass(frozen=True, kw_only=True)
class NumberOption:
    """``keyword N`` (``slack``, ``seed``, ``grow``)."""

    group: ClassVar[str]
    key: ClassVar[str]
    value: Num
    span: Span


@dataclass(frozen=True, kw_only=True)
class NameOption:
    """``keyword NAME`` (``choice``, ``guard``): the name is checked in semantics."""

    group: ClassVar[str]
    key: ClassVar[str]
    name: Word
    span: Span


class AttitudeOption(WordOption):
    group: ClassVar[str] = "attitude"


class ReadingOption(WordOption):
    group: ClassVar[str] = "reading"


class ShortestOption(FlagOption):
    group: ClassVar[str] = "path"
    key: ClassVar[str] = "shortest"


class SlackOption(NumberOption):
    group: ClassVar[str] = "path"
    key: ClassVar[str] = "slack"


class ChoiceOption(NameOption):
    group: ClassVar[str] = "choice"
    key: ClassVar[str] = "choice"


class SeedOption(NumberOption):
    group: ClassVar[str] = "seed"
    key: ClassVar[str] = "seed"


class DecomposeOption(FlagOption):
    group: ClassVar[str] = "decompose"
    key: ClassVar[str] = "decompose"


class GrowOption(NumberOption):
    group: ClassVar[str] = "grow"
    key: ClassVar[str] = "grow"


class GuardOption(NameOption):
    group: ClassVar[str] = "guard"
    key: ClassVar[str] = "guard"


LookaheadOption = (
    AttitudeOption
    | ReadingOption
    | ShortestOption
    | SlackOption
    | ChoiceOption
    | SeedOption
    | DecomposeOption
    | GrowOption
    | GuardOption
)


@dataclass(frozen=True, kw_only=True)
class LookaheadStmt:
    """``lookahead N [options]``."""

    kind: ClassVar[str] = "lookahead"
    n: Num
    options: tuple[LookaheadOption, ...]
    span: Span


# -- changes during a run -----------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class Arrive:
    """``robot N { ... }`` after ``at step K``."""

    id: Num
    items: tuple[RobotItem, ...]
    span: Span


@dataclass(frozen=True, kw_only=True)
class Fail:
    """``fail robot N [remove|obstacle]``."""

    id: Num
    mode: Word | None
    span: Span


@dataclass(frozen=True, kw_only=True)
class BlockCells:
    """``block CELLS``."""

    cells: tuple[Cell, ...]
    span: Span


@dataclass(frozen=True, kw_only=True)
class ChangeStmt:
    """``at step K`` followed by an arrival, a failure or blocked cells."""

    kind: ClassVar[str] = "change"
    step: Num
    what: Arrive | Fail | BlockCells
    span: Span


# -- plain automata --------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class EventNode:
    """``LABEL [NAME] [controllable|uncontrollable]`` in an automaton's ``events``."""

    label: int
    label_span: Span
    name: Word | None
    control: Word | None
    span: Span


@dataclass(frozen=True, kw_only=True)
class EventsBlock:
    """An automaton's ``events { ... }``."""

    items: tuple[EventNode, ...]
    span: Span


State = Word | Range


@dataclass(frozen=True, kw_only=True)
class StateList:
    """A list of state names and ranges after a keyword."""

    states: tuple[State, ...]
    span: Span


class StatesItem(StateList):
    """``states a b 0..3``."""


class InitialItem(StateList):
    """``initial a``."""


class MarkedItem(StateList):
    """``marked a b``."""


@dataclass(frozen=True, kw_only=True)
class Transition:
    """``source -event-> target``."""

    source: Word
    event: Word
    target: Word
    span: Span


AutomatonItem = EventsBlock | StatesItem | InitialItem | MarkedItem | Transition


@dataclass(frozen=True, kw_only=True)
class AutomatonStmt:
    """``automaton NAME { ... }``, or ``automaton NAME from "FILE"`` (``path``; no items)."""

    kind: ClassVar[str] = "automaton"
    name: Word
    items: tuple[AutomatonItem, ...]
    span: Span
    path: str | None = None
    path_span: Span | None = None


@dataclass(frozen=True, kw_only=True)
class EventList:
    """``[a, 11, 20..23]``: events by name, number or range."""

    events: tuple[Word | Range, ...]
    span: Span


@dataclass(frozen=True, kw_only=True)
class Call:
    """``op(A, B, [events])``."""

    op: Word
    args: tuple[Word | EventList, ...]
    span: Span


@dataclass(frozen=True, kw_only=True)
class CompositionStmt:
    """``plant|spec|supervisor|automaton NAME = op(...)``."""

    kind: ClassVar[str] = "composition"
    role: Word  # plant, spec, supervisor, or automaton for `automaton NAME = ...`
    name: Word
    call: Call
    span: Span


# -- files ---------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class IncludeStmt:
    kind: ClassVar[str] = "include"
    path: str
    path_span: Span
    span: Span


@dataclass(frozen=True, kw_only=True)
class ConstStmt:
    kind: ClassVar[str] = "const"
    name: Word
    cells: tuple[Cell, ...]
    span: Span


Statement = (
    IncludeStmt
    | ConstStmt
    | WarehouseStmt
    | SchemeBlock
    | RobotStmt
    | MutexStmt
    | LookaheadStmt
    | CalibrationBlock
    | HostBlock
    | LayoutBlock
    | ChangeStmt
    | AutomatonStmt
    | CompositionStmt
)
