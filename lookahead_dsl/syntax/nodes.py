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

from dataclasses import dataclass, fields
from typing import ClassVar, Literal

from ..diagnostics import Span

# -- what every node shares -----------------------------------------------------


class Node:
    """Equality, hash and repr by a node's fields, as a dataclass would
    generate them, defined once here: each node class then needs only its
    ``__init__`` and the frozen ``__setattr__``/``__delattr__`` made at import
    (39 classes, so this halves the work of importing the module)."""

    __slots__ = ()

    def _values(self) -> tuple[object, ...]:
        return tuple(getattr(self, f.name) for f in fields(self))  # type: ignore[arg-type]

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        assert isinstance(other, Node)
        return self._values() == other._values()

    def __hash__(self) -> int:
        return hash(self._values())

    def __repr__(self) -> str:
        values = ", ".join(f"{f.name}={getattr(self, f.name)!r}" for f in fields(self))  # type: ignore[arg-type]
        return f"{self.__class__.__qualname__}({values})"


# -- values -------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Num(Node):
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


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Range(Node):
    """``LO..HI``: the cells, robots or states from ``lo`` to ``hi``."""

    lo: Num
    hi: Num
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Area(Node):
    """``waiting`` or ``delivery``, where a mutex rule lists cells."""

    name: Literal["waiting", "delivery"]
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Word(Node):
    """A keyword or name with its position (a direction, an option, ...)."""

    text: str
    span: Span


Cell = Num | Range
MutexCell = Num | Range | Area

# -- the warehouse --------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Grid(Node):
    """``grid ROWS x COLUMNS``."""

    rows: Num
    cols: Num
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Waiting(Node):
    """``waiting CELL``: the waiting area's cell number."""

    cell: Num
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Delivery(Node):
    """``delivery CELL``: the delivery area's cell number."""

    cell: Num
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Storage(Node):
    """``storage CELLS [from SIDE]``."""

    cells: tuple[Cell, ...]
    entry: Word | None
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Blocked(Node):
    """``blocked CELLS``: cells no robot may enter."""

    cells: tuple[Cell, ...]
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Oneway(Node):
    """``oneway DIRECTION CELLS``: a lane; no move against the direction
    into, out of or within these cells."""

    direction: Word
    cells: tuple[Cell, ...]
    span: Span


WarehouseItem = Grid | Waiting | Delivery | Storage | Blocked | Oneway


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class WarehouseStmt(Node):
    """``warehouse { ... }``: the grid, its areas, racks and blocked cells."""

    kind: ClassVar[str] = "warehouse"
    items: tuple[WarehouseItem, ...]
    span: Span


# -- the event scheme -------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Offset(Node):
    """``north 1 [controllable|uncontrollable]`` in an ``events { ... }`` block."""

    direction: Word
    value: Num
    control: Word | None
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Multiplier(Node):
    """``multiplier N`` of an event scheme."""

    value: Num
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class SchemeBlock(Node):
    """``events { north 1 east 3 ... [multiplier 10] }``, at the top or in a robot."""

    kind: ClassVar[str] = "events"
    items: tuple[Offset | Multiplier, ...]
    span: Span


# -- settings blocks --------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Setting(Node):
    """``name value`` in a calibration, host or layout block."""

    key: Word
    value: int | float | str
    value_kind: Literal["int", "float", "name", "string"]
    value_span: Span
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class SettingsBlock(Node):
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


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class TaskPart(Node):
    """``start CELL``, ``item CELL`` or ``goal CELL``."""

    key: TaskKey
    cell: Num
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class TaskBlock(Node):
    """``task { start .. [item ..] goal .. }``."""

    items: tuple[TaskPart, ...]
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class RobotToken(Node):
    """``token "..."``: the robot's secret for the permit server."""

    value: str
    span: Span


RobotItem = TaskPart | TaskBlock | SchemeBlock | CalibrationBlock | RobotToken


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class RobotStmt(Node):
    """``robot N { ... }``."""

    kind: ClassVar[str] = "robot"
    id: Num
    items: tuple[RobotItem, ...]
    span: Span


# -- mutual exclusion -----------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class MutexStmt(Node):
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


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class WordOption(Node):
    """An option that is one keyword of its group (``optimistic``, ``horizon``)."""

    group: ClassVar[str]
    word: Word
    span: Span

    @property
    def key(self) -> str:
        return self.word.text


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class FlagOption(Node):
    """An option that is its keyword alone (``shortest``, ``decompose``)."""

    group: ClassVar[str]
    key: ClassVar[str]
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class NumberOption(Node):
    """``keyword N`` (``slack``, ``seed``, ``grow``, ``admit``)."""

    group: ClassVar[str]
    key: ClassVar[str]
    value: Num
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class NameOption(Node):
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


class AdmitOption(NumberOption):
    group: ClassVar[str] = "admit"
    key: ClassVar[str] = "admit"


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
    | AdmitOption
)


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class LookaheadStmt(Node):
    """``lookahead N [options]``."""

    kind: ClassVar[str] = "lookahead"
    n: Num
    options: tuple[LookaheadOption, ...]
    span: Span


# -- changes during a run -----------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Arrive(Node):
    """``robot N { ... }`` after ``at step K``."""

    id: Num
    items: tuple[RobotItem, ...]
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Fail(Node):
    """``fail robot N [remove|obstacle]``."""

    id: Num
    mode: Word | None
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class BlockCells(Node):
    """``block CELLS``."""

    cells: tuple[Cell, ...]
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class ChangeStmt(Node):
    """``at step K`` followed by an arrival, a failure or blocked cells."""

    kind: ClassVar[str] = "change"
    step: Num
    what: Arrive | Fail | BlockCells
    span: Span


# -- plain automata --------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class EventNode(Node):
    """``LABEL [NAME] [controllable|uncontrollable]`` in an automaton's ``events``."""

    label: int
    label_span: Span
    name: Word | None
    control: Word | None
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class EventsBlock(Node):
    """An automaton's ``events { ... }``."""

    items: tuple[EventNode, ...]
    span: Span


State = Word | Range


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class StateList(Node):
    """A list of state names and ranges after a keyword."""

    states: tuple[State, ...]
    span: Span


class StatesItem(StateList):
    """``states a b 0..3``."""


class InitialItem(StateList):
    """``initial a``."""


class MarkedItem(StateList):
    """``marked a b``."""


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Transition(Node):
    """``source -event-> target``."""

    source: Word
    event: Word
    target: Word
    span: Span


AutomatonItem = EventsBlock | StatesItem | InitialItem | MarkedItem | Transition


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class AutomatonStmt(Node):
    """``automaton NAME { ... }``, or ``automaton NAME from "FILE"`` (``path``; no items)."""

    kind: ClassVar[str] = "automaton"
    name: Word
    items: tuple[AutomatonItem, ...]
    span: Span
    path: str | None = None
    path_span: Span | None = None


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class EventList(Node):
    """``[a, 11, 20..23]``: events by name, number or range."""

    events: tuple[Word | Range, ...]
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Call(Node):
    """``op(A, B, [events])``."""

    op: Word
    args: tuple[Word | EventList, ...]
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class CompositionStmt(Node):
    """``plant|spec|supervisor|automaton NAME = op(...)``."""

    kind: ClassVar[str] = "composition"
    role: Word  # plant, spec, supervisor, or automaton for `automaton NAME = ...`
    name: Word
    call: Call
    span: Span


# -- files ---------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class IncludeStmt(Node):
    """``include "FILE"``; ``path_span`` is the position of the string."""

    kind: ClassVar[str] = "include"
    path: str
    path_span: Span
    span: Span


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class ConstStmt(Node):
    """``const NAME = CELLS``: a name for a list of cells."""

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
