"""Robot automata, the paper's eq. (1)-(3).

For robot ``k`` with task (start, item, goal) the states are the waiting area
0, every cell on every path leg, the item and the delivery 71 (the only
marker state); the transitions are the path moves plus
``0 -k5-> start``, ``above -k5-> item``, ``item -k5-> below`` and
``goal -k5-> 71`` (eq. (2)'s ``[below, k5, goal]`` is read as
``[item, k5, below]``: docs/design.md).  For a rack with another entry side, "above" and
"below" are the cells on its entry and exit sides and the rack moves go in
that direction.

A task without an item (``Task.item`` None) has one leg, all shortest paths
from its start to its goal, and no rack moves.

Several tasks run in sequence: after reaching goal ``i`` (the item is handed
over beside the delivery) the robot drives along all shortest paths from
goal ``i`` to start ``i+1``; only the last goal moves on to 71.  So 0 and 71
occur once, while a grid cell may occur on several legs: each occurrence is
its own state (keyed by cell and leg), which keeps the automaton
deterministic; ``RobotModel.occurrence`` numbers them.

:func:`resume_model` replans the rest of a robot's tasks from where it is
(e.g. around a cell blocked during a run).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Hashable, Iterable

from ..automata.automaton import Automaton, Event
from ..diagnostics import Diagnostic, DiagnosticError
from ..semantics.model import DIRECTIONS, OPPOSITE, Lookahead, Model, Robot, Task, Warehouse
from .free_grid import FreeGrid, free_grid
from .grid import free_graph, rack_passage
from .paths import Leg, NoPath, shortest_leg, slack_leg

if TYPE_CHECKING:
    import networkx as nx


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A robot's automaton with the cell of every state.

    - ``robot``: the robot id; ``automaton``: initial state 0 (the waiting
      area; for :func:`resume_model` the cell it resumes at), the one marker
      state is the last, the delivery;
    - ``cells[s]``: the cell of state ``s`` (waiting 0, delivery 71);
    - ``occurrence[s]``: ``n`` when ``s`` is the ``n``-th occurrence (1-based)
      of its cell along the robot's tasks (for ``--at cell:n``);
    - ``segment[s]``: which part of the tasks ``s`` lies on (0 waiting, then
      one number per leg, item and the delivery, in task order);
    - ``direction[label]``: "north", "east", "south" or "west";
    - ``labels[direction]``: the reverse map;
    - ``part[s]``: ``(task index, part)`` with part one of "waiting",
      "start", "approach" (goal of the task before -> start), "fetch"
      (start -> front of the item), "item", "exit" (behind the item),
      "deliver" (-> goal) and "delivery"; a leg's last cell belongs to it.
    """

    robot: int
    automaton: Automaton
    cells: tuple[int, ...]
    occurrence: tuple[int, ...]
    direction: dict[int, str]
    segment: tuple[int, ...] = ()
    tasks: tuple[Task, ...] = ()
    labels: dict[str, int] = field(default_factory=dict)
    part: tuple[tuple[int, str], ...] = ()

    @property
    def delivery(self) -> int:
        """The marker state (the delivery)."""
        return len(self.cells) - 1

    def states_of(self, cell: int) -> list[int]:
        """Every state of ``cell``, in state order."""
        return [s for s, c in enumerate(self.cells) if c == cell]

    def state_of(self, cell: int, occurrence: int | None = None) -> int:
        """The state for ``cell`` (``occurrence``: its n-th occurrence).

        Raises ``ValueError`` when the cell is not in the model, the
        occurrence does not exist, or a bare cell occurs more than once.
        Within one occurrence (slack paths give a cell several states) the
        state closest to the start of that leg is chosen.
        """
        states = self.states_of(cell)
        if not states:
            raise ValueError(f"cell {cell} is not on robot {self.robot}'s paths")
        count = max(self.occurrence[s] for s in states)
        if occurrence is None:
            if count > 1:
                raise ValueError(
                    f"cell {cell} occurs {count} times along robot {self.robot}'s tasks; "
                    f"say which with {cell}:1 .. {cell}:{count}"
                )
            occurrence = 1
        matching = [s for s in states if self.occurrence[s] == occurrence]
        if not matching:
            raise ValueError(f"cell {cell} occurs {count} time(s) along robot {self.robot}'s tasks, not {occurrence}")
        return matching[0]


def robot_events(model: Model, robot: Robot) -> tuple[list[Event], dict[int, str]]:
    """The robot's four move events (Table 1) and ``label -> direction``."""
    scheme = model.scheme_for(robot)
    events: list[Event] = []
    direction: dict[int, str] = {}
    for d in DIRECTIONS:
        label = scheme.label(robot.id, d)
        events.append(Event(label, d not in scheme.uncontrollable, f"{d}{robot.id}"))
        direction[label] = d
    return events, direction


def robot_model(
    model: Model,
    robot: Robot,
    *,
    blocked: Iterable[int] = frozenset(),
    lookahead: Lookahead | None = None,
) -> RobotModel:
    """Robot ``robot``'s automaton per eq. (1)-(3) (see the module docstring).

    ``blocked``: extra cells no path may use; ``lookahead``: the path policy
    (default: the model's).  Raises :class:`DiagnosticError` when a task
    cannot be done.
    """
    plan = _Plan.of(model, robot, blocked, lookahead)
    builder = _Builder(plan.warehouse.waiting, plan.labels, (0, "waiting"))
    prev = builder.initial
    for index in range(len(robot.tasks)):
        prev = _add_task(builder, plan, index, prev)
    return _deliver(builder, plan, prev)


def resume_model(
    model: Model,
    robot: Robot,
    current: RobotModel,
    state: int,
    *,
    blocked: Iterable[int] = frozenset(),
    lookahead: Lookahead | None = None,
) -> RobotModel:
    """The rest of the robot's tasks from ``state`` of ``current``, replanned.

    The new model's initial state 0 is the cell of ``state``; from there it
    follows the same plan (the rest of the current leg, the item, the later
    tasks, 71) with paths that avoid ``blocked``, e.g. cells blocked during a
    run (the paper's Remark 2).  When ``robot`` has more tasks than
    ``current`` (tasks added during a run), they follow; a robot already at
    the delivery goes back onto its last goal and sets off from there.
    Raises :class:`DiagnosticError` when the rest cannot be done.
    """
    index, part = current.part[state]
    if part == "waiting":
        return robot_model(model, robot, blocked=blocked, lookahead=lookahead)
    here = current.cells[state]
    plan = _Plan.of(model, robot, blocked, lookahead, leave=here)
    builder = _Builder(here, plan.labels, (index, part))
    if part == "delivery":
        done = len(current.tasks)
        if len(robot.tasks) <= done:
            return builder.finish(plan)
        # New tasks for a delivered robot: back from the delivery spot onto
        # the last goal, then on from there (not from the parking spot).
        prev = builder.add_point(robot.tasks[done - 1].goal, (done - 1, "deliver"))
        builder.move(builder.initial, plan.labels[OPPOSITE[_DELIVERY_MOVE]], prev)
        first_new = done
    else:
        prev = _add_task(builder, plan, index, builder.initial, resume=part)
        first_new = index + 1
    for later in range(first_new, len(robot.tasks)):
        prev = _add_task(builder, plan, later, prev)
    return _deliver(builder, plan, prev)


@dataclass(frozen=True)
class _Plan:
    """What every leg of one robot needs."""

    model: Model
    robot: Robot
    grid: FreeGrid
    blocked: frozenset[int]
    leave: int | None
    policy: Lookahead
    events: list[Event]
    direction: dict[int, str]
    labels: dict[str, int]

    @staticmethod
    def of(
        model: Model, robot: Robot, blocked: Iterable[int], lookahead: Lookahead | None, leave: int | None = None
    ) -> _Plan:
        """``leave``: the cell the robot stands on; when it is blocked (a cell
        blocked under a robot) the robot may still leave it, never re-enter."""
        if model.warehouse is None:
            raise DiagnosticError(Diagnostic("E451", "the spec has no warehouse", None))
        events, direction = robot_events(model, robot)
        labels = {d: l for l, d in direction.items()}
        blocked = frozenset(blocked)
        grid = free_grid(model.warehouse, blocked - {leave})
        if leave is not None and leave in blocked and leave in grid:
            grid = grid.entered_never(leave)
        policy = lookahead or model.lookahead
        return _Plan(model, robot, grid, blocked, leave, policy, events, direction, labels)

    def graph(self) -> nx.DiGraph:
        """The free grid as a networkx graph (for slack paths)."""
        import networkx as nx  # slack paths only

        graph = free_graph(self.warehouse, self.blocked - {self.leave})
        if self.leave in self.blocked and self.leave in graph:
            graph = nx.DiGraph(graph)
            graph.remove_edges_from(list(graph.in_edges(self.leave)))
        return graph

    @property
    def warehouse(self) -> Warehouse:
        """The model's warehouse (:meth:`of` refuses a model without one)."""
        assert self.model.warehouse is not None, "_Plan.of checks the model has a warehouse"
        return self.model.warehouse

    def passage(self, task: Task, item: int) -> tuple[int, str, int]:
        """The cells in front of and behind ``item``, and the move through it."""
        entry, through, exit_ = rack_passage(self.warehouse, item)
        for cell, side in ((entry, "in front of"), (exit_, "behind")):
            if cell is None or cell not in self.grid:
                raise _task_error(self.robot, task, f"the cell {side} item {task.item} is not free")
        assert entry is not None and exit_ is not None, "the loop above raises when either is off the grid"
        if not (self.warehouse.allows(entry, item) and self.warehouse.allows(item, exit_)):
            raise _task_error(
                self.robot,
                task,
                f"the way through item {task.item}'s rack (in from cell {entry}, out to cell {exit_}) "
                "goes against a `oneway` lane",
                " or change the `oneway` lanes",
            )
        return entry, through, exit_

    def leg(self, task: Task, source: int, target: int, heading: str | None) -> Leg:
        try:
            if self.policy.path == "slack":
                return slack_leg(self.graph(), source, target, self.policy.slack, heading)
            return shortest_leg(self.grid, source, target)
        except NoPath as exc:
            why = f" ({exc.reason})" if exc.reason else ""
            lanes = " or change the `oneway` lanes" if self.warehouse.lanes else ""
            raise _task_error(self.robot, task, f"no path from cell {source} to cell {target}{why}", lanes) from None


# The move from the last goal into the delivery (the spot south of the goal).
_DELIVERY_MOVE = "south"

# Where a resumed task picks up: 0 reach the start, 1 fetch, 2 in the rack,
# 3 deliver to the goal.
_STAGE = {"start": 0, "approach": 0, "fetch": 1, "item": 2, "exit": 3, "deliver": 3}


def _add_task(builder: _Builder, plan: _Plan, index: int, prev: int, resume: str | None = None) -> int:
    """Add task ``index``'s legs after state ``prev`` (from part ``resume`` of
    it when resuming); returns the goal's state.  A task without an item
    drives from its start straight to its goal."""
    task = plan.robot.tasks[index]
    passage = plan.passage(task, task.item) if task.item is not None else None
    first = _STAGE[resume] if resume else 0
    at, heading = prev, None
    if first == 0 and resume is None and index == 0:
        # From the waiting area, which is no grid cell: any first move is
        # allowed (as with `shortest`), north included.
        at = builder.add_point(task.start, (index, "start"))
        builder.move(prev, plan.labels["south"], at)
    elif first == 0 and resume != "start":
        leg = plan.leg(task, builder.cells[prev], task.start, None)
        at = builder.add_leg(leg, prev, (index, "approach"))
    if passage is not None:
        at, heading = _pass_item(builder, plan, index, passage, at, first)
    leg = plan.leg(task, builder.cells[at], task.goal, heading)
    return builder.add_leg(leg, at, (index, "deliver"))


def _pass_item(
    builder: _Builder, plan: _Plan, index: int, passage: tuple[int, str, int], at: int, first: int
) -> tuple[int, str | None]:
    """Task ``index``'s legs to the cell in front of its item, through the
    rack and out behind it (from stage ``first`` on); returns the state
    behind the item and the heading there (None when not yet moved)."""
    entry, through, exit_ = passage
    task = plan.robot.tasks[index]
    assert task.item is not None, "only a task with an item has a passage"
    heading = None
    if first <= 1:
        leg = plan.leg(task, builder.cells[at], entry, heading)
        above = builder.add_leg(leg, at, (index, "fetch"))
        at = builder.add_point(task.item, (index, "item"))
        builder.move(above, plan.labels[through], at)
    if first <= 2:
        below = builder.add_point(exit_, (index, "exit"))
        builder.move(at, plan.labels[through], below)
        at, heading = below, through
    return at, heading


def _deliver(builder: _Builder, plan: _Plan, prev: int) -> RobotModel:
    """The last goal's move into the delivery, and the finished model."""
    last = max(len(plan.robot.tasks) - 1, 0)
    goal = builder.add_point(plan.warehouse.delivery_cell, (last, "delivery"))
    builder.move(prev, plan.labels[_DELIVERY_MOVE], goal)
    return builder.finish(plan)


def _task_error(robot: Robot, task: Task, message: str, also: str = "") -> DiagnosticError:
    return DiagnosticError(
        Diagnostic(
            "E452",
            f"robot {robot.id}: {message}",
            task.span or robot.span,
            f"move the start, item or goal, or unblock the cells between them{also}",
        )
    )


class _Builder:
    """Collects states (cell, segment, part) and transitions, then numbers them."""

    def __init__(self, first: int, labels: dict[str, int], part: tuple[int, str]) -> None:
        self.labels = labels
        self.cells: list[int] = []
        self.segments: list[int] = []
        self.parts: list[tuple[int, str]] = []
        self.transitions: list[tuple[int, int, int]] = []
        self.segment = 0
        self.part = part
        self.initial = self._new(first)

    def _new(self, cell: int) -> int:
        self.cells.append(cell)
        self.segments.append(self.segment)
        self.parts.append(self.part)
        return len(self.cells) - 1

    def add_point(self, cell: int, part: tuple[int, str]) -> int:
        """A one-state segment (the start, an item, an exit cell, 71)."""
        self.segment += 1
        self.part = part
        return self._new(cell)

    def move(self, src: int, label: int, dst: int) -> None:
        self.transitions.append((src, label, dst))

    def add_leg(self, leg: Leg, source_state: int, part: tuple[int, str]) -> int:
        """Add a leg whose source node is ``source_state``; returns its target."""
        self.segment += 1
        self.part = part
        new = [node for node in leg.ordered_nodes() if node != leg.source]
        first = len(self.cells)
        state: dict[Hashable, int] = dict(zip(new, range(first, first + len(new))))
        state[leg.source] = source_state
        self.cells.extend(leg.cells[node] for node in new)
        self.segments.extend([self.segment] * len(new))
        self.parts.extend([part] * len(new))
        labels = self.labels
        self.transitions.extend((state[a], labels[d], state[b]) for a, b, d in leg.edges)
        return state[leg.target]

    def finish(self, plan: _Plan) -> RobotModel:
        occurrence = _occurrences(self.cells, self.segments)
        # Deterministic by construction (one move per direction out of a
        # state), so the transitions go straight into the table, by label.
        delta: list[dict[int, int]] = [{} for _ in self.cells]
        self.transitions.sort()
        for src, label, dst in self.transitions:
            delta[src][label] = dst
        self.transitions = []  # in the table now: the list goes before the labels are made
        automaton = Automaton(
            f"ROBOT{plan.robot.id}",
            {e.label: e for e in plan.events},
            delta,
            0,
            [len(self.cells) - 1],
            _state_labels(self.cells, occurrence),
        )
        return RobotModel(
            plan.robot.id,
            automaton,
            tuple(self.cells),
            occurrence,
            dict(plan.direction),
            tuple(self.segments),
            plan.robot.tasks,
            dict(plan.labels),
            tuple(self.parts),
        )


def _occurrences(cells: list[int], segments: list[int]) -> tuple[int, ...]:
    """For each state, the rank of its segment among its cell's segments.

    The builder numbers segments in the order it adds them, so they never
    decrease along the states: a cell's rank grows when its segment changes.
    """
    if len(set(cells)) == len(cells):
        return (1,) * len(cells)
    last: dict[int, int] = {}
    rank: dict[int, int] = {}
    out: list[int] = []
    for cell, seg in zip(cells, segments):
        if last.get(cell) != seg:
            last[cell] = seg
            rank[cell] = rank.get(cell, 0) + 1
        out.append(rank[cell])
    return tuple(out)


def _state_labels(cells: list[int], occurrence: tuple[int, ...]) -> list[Hashable]:
    """The cell when it has one state, else ``"cell:n"`` (``"cell:n.j"`` if
    one occurrence has several states, as slack paths give)."""
    per_cell: dict[int, int] = {}
    for c in cells:
        per_cell[c] = per_cell.get(c, 0) + 1
    if len(per_cell) == len(cells):
        return list(cells)
    labels: list[Hashable] = []
    counter: dict[tuple[int, int], int] = {}
    for c, n in zip(cells, occurrence):
        if per_cell[c] == 1:
            labels.append(c)
            continue
        j = counter[(c, n)] = counter.get((c, n), 0) + 1
        labels.append(f"{c}:{n}" if j == 1 else f"{c}:{n}.{j}")
    return labels


def robot_models(
    model: Model, *, blocked: Iterable[int] = frozenset(), lookahead: Lookahead | None = None
) -> list[RobotModel]:
    """Every robot's model, in robot order."""
    return [
        robot_model(model, r, blocked=blocked, lookahead=lookahead) for r in sorted(model.robots, key=lambda r: r.id)
    ]
