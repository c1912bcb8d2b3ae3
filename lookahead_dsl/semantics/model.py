"""The checked model of a ``.des`` file: what every later stage consumes.

Everything here is plain, frozen data with defaults, so later stages (the
warehouse compiler, the online supervisor, the firmware generator, the host)
never see syntax.  Positions (:class:`~lookahead_dsl.diagnostics.Span`) are
kept where a later stage may still need to point at the source, and are left
out of equality so that ``fmt`` round trips compare models by meaning.

Cells are numbered 1..rows*cols row-major, as in the paper's Fig. 3.  Cell 0
(``Warehouse.waiting``) is the waiting area, ``Warehouse.delivery`` (default
rows*cols + 1, the paper's 71) the delivery.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Iterable, Iterator

from ..diagnostics import Span
from .options import (
    DIRECTIONS,
    Attitude,
    Choice,
    Direction,
    FailMode,
    Guard,
    LineColor,
    MotorPort,
    OnSilence,
    PathMode,
    Reading,
    Role,
    SensorPort,
    Transport,
)

# Unit moves (drow, dcol) for each direction.
MOVES: dict[str, tuple[int, int]] = {"north": (-1, 0), "east": (0, 1), "south": (1, 0), "west": (0, -1)}
OPPOSITE: dict[str, Direction] = {"north": "south", "south": "north", "east": "west", "west": "east"}


def _pos() -> Span | None:
    return field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Rack:
    """A storage cell; entered from ``entry`` (the side the robot comes from:
    "north" = from above, the paper's rule) and left by the opposite side."""

    cell: int
    entry: Direction = "north"


@dataclass(frozen=True)
class Lane:
    """``oneway DIRECTION CELLS``: no move against ``direction`` into, out of
    or within ``cells`` (an east lane: no move west touches its cells)."""

    direction: Direction
    cells: frozenset[int]
    span: Span | None = _pos()


@dataclass(frozen=True)
class Warehouse:
    rows: int
    cols: int
    waiting: int = 0
    delivery: int | None = None  # None: rows*cols + 1
    racks: tuple[Rack, ...] = ()
    blocked: frozenset[int] = frozenset()
    span: Span | None = _pos()
    lanes: tuple[Lane, ...] = ()

    @property
    def delivery_cell(self) -> int:
        return self.delivery if self.delivery is not None else self.rows * self.cols + 1

    # The warehouse never changes: what is derived from its racks is worked
    # out once (cached_property writes the instance's __dict__, frozen or not).
    @cached_property
    def rack_cells(self) -> frozenset[int]:
        return frozenset(r.cell for r in self.racks)

    @cached_property
    def _rack_at(self) -> dict[int, Rack]:
        return {r.cell: r for r in self.racks}

    @cached_property
    def _walls(self) -> frozenset[int]:
        return self.rack_cells | self.blocked

    @cached_property
    def _against(self) -> dict[int, frozenset[tuple[int, int]]]:
        """For each lane cell, the (row, column) steps no move into or out of it makes."""
        out: dict[int, set[tuple[int, int]]] = {}
        for lane in self.lanes:
            dr, dc = MOVES[lane.direction]
            for c in lane.cells:
                out.setdefault(c, set()).add((-dr, -dc))
        return {c: frozenset(s) for c, s in out.items()}

    def allows(self, a: int, b: int) -> bool:
        """Whether the lanes let a robot move from cell ``a`` to its neighbour ``b``."""
        against = self._against
        if not against or (a not in against and b not in against):
            return True
        (ra, ca), (rb, cb) = self.coords(a), self.coords(b)
        step = (rb - ra, cb - ca)
        return step not in against.get(a, ()) and step not in against.get(b, ())

    def rack(self, cell: int) -> Rack | None:
        return self._rack_at.get(cell)

    def coords(self, cell: int) -> tuple[int, int]:
        """0-based (row, col) of a grid cell 1..rows*cols."""
        return (cell - 1) // self.cols, (cell - 1) % self.cols

    def cell_at(self, row: int, col: int) -> int | None:
        if 0 <= row < self.rows and 0 <= col < self.cols:
            return row * self.cols + col + 1
        return None

    def neighbour(self, cell: int, direction: str) -> int | None:
        r, c = self.coords(cell)
        dr, dc = MOVES[direction]
        return self.cell_at(r + dr, c + dc)

    def walls(self, blocked: Iterable[int] = ()) -> frozenset[int]:
        """The grid cells no robot may drive through: racks, blocked cells and ``blocked``."""
        extra = frozenset(blocked)
        return self._walls | extra if extra else self._walls

    def is_free(self, cell: int, blocked: Iterable[int] = ()) -> bool:
        """A cell a robot may drive through: in the grid, not a rack, not blocked."""
        return 1 <= cell <= self.rows * self.cols and cell not in self.walls(blocked)

    def free_cells(self, blocked: Iterable[int] = ()) -> list[int]:
        """The free cells (see :meth:`is_free`), in order."""
        walls = self.walls(blocked)
        return [c for c in range(1, self.rows * self.cols + 1) if c not in walls]

    def free_moves(self, cell: int, walls: frozenset[int], backward: bool = False) -> Iterator[tuple[str, int]]:
        """``(direction, cell)`` for each move from ``cell`` to a grid cell not
        in ``walls`` (``backward``: each move from such a cell to ``cell``)."""
        for direction in DIRECTIONS:
            other = self.neighbour(cell, direction)
            if (
                other is not None
                and other not in walls
                and (self.allows(other, cell) if backward else self.allows(cell, other))
            ):
                yield direction, other

    def reachable(self, source: int, blocked: Iterable[int] = (), backward: bool = False) -> set[int]:
        """The free cells a robot can reach from ``source`` (itself included);
        ``backward``: the free cells from which a robot can reach ``source``."""
        walls = self.walls(blocked)
        seen = {source}
        todo = deque([source])
        while todo:
            for _, other in self.free_moves(todo.popleft(), walls, backward):
                if other not in seen:
                    seen.add(other)
                    todo.append(other)
        return seen

    def connected(self, a: int, b: int) -> bool:
        """Whether a robot can drive between free cells ``a`` and ``b`` (moves go
        both ways, so this is :meth:`reachable` without a search each time)."""
        parts = self._parts
        return a in parts and parts.get(b) == parts[a]

    @cached_property
    def _parts(self) -> dict[int, int]:
        """Free cell -> the number of its connected part (one breadth-first pass)."""
        walls, cols, size = self._walls, self.cols, self.rows * self.cols
        parts: dict[int, int] = {}
        count = 0
        for first in range(1, size + 1):
            if first in parts or first in walls:
                continue
            part = parts[first] = count
            count += 1
            todo = [first]
            while todo:
                cell = todo.pop()
                col = (cell - 1) % cols
                for other in (cell - cols, cell + cols, cell - 1 if col else 0, cell + 1 if col + 1 < cols else 0):
                    if 0 < other <= size and other not in walls and other not in parts:
                        parts[other] = part
                        todo.append(other)
        return parts

    def rack_passage(self, item: int) -> tuple[int | None, str, int | None]:
        """``(entry_cell, direction, exit_cell)`` for passing through rack ``item``.

        The robot drives from the entry cell (beside the rack on its entry
        side; north when ``item`` is no rack) into the rack and on, in the
        same direction, to the exit cell on the opposite side.  A cell is
        ``None`` when it falls outside the grid.
        """
        rack = self.rack(item)
        entry = rack.entry if rack is not None else "north"
        return self.neighbour(item, entry), OPPOSITE[entry], self.neighbour(item, OPPOSITE[entry])


@dataclass(frozen=True)
class EventScheme:
    """Robot k's event for a direction is ``multiplier * k + offsets[dir]``
    (the paper's Table 1: 10k+1 north, +3 east, +5 south, +7 west)."""

    offsets: tuple[tuple[str, int], ...] = (("north", 1), ("east", 3), ("south", 5), ("west", 7))
    multiplier: int = 10
    uncontrollable: frozenset[str] = frozenset()  # directions that are uncontrollable

    def label(self, robot: int, direction: str) -> int:
        return self.multiplier * robot + dict(self.offsets)[direction]

    def direction(self, label: int) -> tuple[int, str] | None:
        """(robot, direction) of a label, or None."""
        robot, off = divmod(label, self.multiplier)
        for d, o in self.offsets:
            if o == off:
                return robot, d
        return None


@dataclass(frozen=True)
class Task:
    """Drive from ``start`` through rack ``item`` to ``goal``; with no item
    (``None``) straight from ``start`` to ``goal``."""

    start: int
    item: int | None
    goal: int
    span: Span | None = _pos()

    @property
    def stops(self) -> tuple[tuple[str, int], ...]:
        """``("start", cell), ("item", cell), ("goal", cell)``, the item left
        out when there is none."""
        item = (("item", self.item),) if self.item is not None else ()
        return (("start", self.start), *item, ("goal", self.goal))


@dataclass(frozen=True)
class Calibration:
    """Firmware calibration; millimetres, mm/s, deg/s, percent reflection."""

    wheel_diameter: float = 56.0
    axle_track: float = 114.0
    drive_speed: float = 150.0
    turn_rate: float = 90.0
    kp: float = 1.2
    line_threshold: float = 30.0  # reflection below this = on a line
    line_color: LineColor = "black"  # "black" (reflection) or "blue" (rgb)
    left_motor: MotorPort = "B"
    right_motor: MotorPort = "C"
    left_sensor: SensorPort = "S1"
    right_sensor: SensorPort = "S4"
    sensor_offset: float = 60.0  # from the wheel axle forward to the sensors

    def ports(self) -> dict[str, str]:
        """The four device ports by setting name."""
        return {
            "left_motor": self.left_motor,
            "right_motor": self.right_motor,
            "left_sensor": self.left_sensor,
            "right_sensor": self.right_sensor,
        }


@dataclass(frozen=True)
class Robot:
    id: int
    tasks: tuple[Task, ...]
    calibration: Calibration = Calibration()
    token: str | None = None
    events: EventScheme | None = None  # per-robot override of the scheme
    span: Span | None = _pos()


@dataclass(frozen=True)
class Mutex:
    """At most ``capacity`` robots of ``robots`` (None: all) in one zone of
    ``cells`` (None: every grid cell; waiting and delivery are always exempt
    unless listed explicitly).  ``zone``: the cells are one zone (``mutex
    zone CELLS capacity K``); otherwise each cell is a zone of its own with
    capacity 1 (``mutex cells CELLS``: no two robots in one cell)."""

    cells: frozenset[int] | None = None
    robots: frozenset[int] | None = None
    name: str | None = None
    span: Span | None = _pos()
    capacity: int = 1
    zone: bool = False


@dataclass(frozen=True)
class Lookahead:
    n: int = 3
    attitude: Attitude = "optimistic"
    reading: Reading = "window"
    path: PathMode = "shortest"
    slack: int = 0
    choice: Choice = "smallest"
    seed: int = 0
    decompose: bool = False
    grow: int = 0  # variable lookahead: retry with N+1 .. grow when stuck (0: off)
    guard: Guard = "off"  # the blocking answer
    admit: int | None = None  # at most this many robots on the grid at once (None: no limit)
    # The kinds of option the line names ("guard", "reading", ...), like a span
    # a fact about the text, not the settings: ignored by ==.
    written: tuple[str, ...] = field(default=(), compare=False, repr=False)
    span: Span | None = _pos()


@dataclass(frozen=True)
class Host:
    address: str = "127.0.0.1"
    port: int = 5050
    transport: Transport = "tcp"
    heartbeat: float = 1.0
    on_silence: OnSilence = "wait"


@dataclass(frozen=True)
class Layout:
    """Physical layout: cells ``cell_mm`` apart; each robot parks one cell to
    the ``parking_side`` of its start (facing back) and delivers one cell to
    the ``delivery_side`` of its goal (docs/design.md, physical layout)."""

    cell_mm: float = 300.0
    parking_side: Direction = "north"
    delivery_side: Direction = "south"


@dataclass(frozen=True)
class Change:
    """A change during a run, at event count ``step``.

    ``kind`` is "arrive" (``robot`` with its tasks joins, or an existing robot
    gets more tasks), "fail" (``robot`` stops: ``mode`` "remove" or
    "obstacle") or "block" (``cell`` becomes blocked)."""

    step: int
    kind: str
    robot: Robot | None = None
    robot_id: int | None = None
    cell: int | None = None
    mode: FailMode = "obstacle"
    span: Span | None = _pos()


@dataclass(frozen=True)
class EventDecl:
    label: int
    name: str | None
    controllable: bool


@dataclass(frozen=True)
class AutomatonDecl:
    """A generic automaton written out in the file."""

    name: str
    events: tuple[EventDecl, ...]
    states: tuple[str, ...]
    initial: str
    marked: tuple[str, ...]
    transitions: tuple[tuple[str, int, str], ...]
    span: Span | None = _pos()


@dataclass(frozen=True)
class Composition:
    """``kind NAME = op(args...)``, e.g. ``plant FACT = sync(MACH1, MACH2)``."""

    kind: Role
    name: str
    op: str  # "sync", "meet", "supcon", "trim", "selfloop", ...
    args: tuple[str | int | tuple[int, ...], ...]
    span: Span | None = _pos()


@dataclass(frozen=True)
class Model:
    file: str
    warehouse: Warehouse | None = None
    scheme: EventScheme = EventScheme()
    robots: tuple[Robot, ...] = ()
    mutex: tuple[Mutex, ...] = ()
    lookahead: Lookahead = Lookahead()
    host: Host = Host()
    layout: Layout = Layout()
    changes: tuple[Change, ...] = ()
    automata: tuple[AutomatonDecl, ...] = ()
    compositions: tuple[Composition, ...] = ()
    constants: tuple[tuple[str, int], ...] = ()

    def robot(self, rid: int) -> Robot | None:
        for r in self.robots:
            if r.id == rid:
                return r
        return None

    def scheme_for(self, robot: Robot) -> EventScheme:
        return robot.events if robot.events is not None else self.scheme


def fleet(model: Model) -> list[Robot]:
    """Every robot that takes part in the run, by id, with all its tasks in order.

    The spec's robots and those that arrive later (``Change(kind="arrive")``);
    an arrival for a robot already known appends its tasks, in step order.
    """
    robots = {r.id: r for r in model.robots}
    for change in sorted(model.changes, key=lambda c: c.step):
        if change.kind != "arrive" or change.robot is None:
            continue
        known = robots.get(change.robot.id)
        if known is None:
            robots[change.robot.id] = change.robot
        else:
            robots[known.id] = replace(known, tasks=known.tasks + change.robot.tasks)
    return [robots[k] for k in sorted(robots)]
