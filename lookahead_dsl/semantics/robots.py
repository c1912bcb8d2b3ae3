"""Robots and their tasks: ``robot N { ... }`` and the checks of each task."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..diagnostics import Span
from ..syntax.nodes import CalibrationBlock, RobotItem, RobotStmt, RobotToken, SchemeBlock, TaskBlock, TaskPart
from . import grid, settings
from .model import Calibration, EventScheme, Robot, Task, Warehouse
from .report import Report
from .values import Values


@dataclass
class RobotContext:
    """What the robot checks need to know about the rest of the file (the
    robots declared so far, the arrivals, the grid and the event scheme)."""

    warehouse: Warehouse | None
    scheme: EventScheme
    calibration: Calibration
    values: Values
    report: Report
    known: dict[int, Span] = field(default_factory=dict)  # robot id -> declared at
    arrivals: dict[int, int] = field(default_factory=dict)  # new robot id -> first arrival step
    arrived: set[int] = field(default_factory=set)  # arrivals checked so far


def robot(statement: RobotStmt, context: RobotContext) -> Robot | None:
    """A ``robot N { ... }`` statement."""
    rid = statement.id
    report = context.report
    if rid.literal < 1:
        report.error("E203", f"robot {rid.literal}: robot numbers start at 1", rid.span)
        return None
    if rid.literal in context.known:
        report.error(
            "E202",
            f"robot {rid.literal} is declared twice",
            rid.span,
            "give each robot its own number, or put several tasks in one robot block",
            notes=((context.known[rid.literal], "first declared here"),),
        )
        return None
    context.known[rid.literal] = rid.span
    return robot_body(rid.literal, statement.items, statement.span, statement.span, context)


def robot_body(rid: int, items: tuple[RobotItem, ...], body: Span, span: Span, context: RobotContext) -> Robot:
    """The robot a ``robot N { ... }`` body declares (a statement or an arrival);
    ``body`` is where the body is written, ``span`` the whole statement."""
    tasks = _tasks(rid, items, body, context)
    scheme, calibration, token = None, context.calibration, None
    for item in items:
        if isinstance(item, SchemeBlock):
            scheme = settings.scheme(item, context.values, context.report, context.scheme)
        elif isinstance(item, CalibrationBlock):
            values = settings.read_settings(item, context.report)
            settings.calibration_pairs({**context.calibration.ports(), **values}, item.span, context.report)
            calibration = settings.calibration(values, context.calibration)
        elif isinstance(item, RobotToken):
            token = item.value
    return Robot(rid, tasks, calibration, token, scheme, span)


def _tasks(rid: int, items: tuple[RobotItem, ...], span: Span, context: RobotContext) -> tuple[Task, ...]:
    loose = [i for i in items if isinstance(i, TaskPart)]
    blocks = [i for i in items if isinstance(i, TaskBlock)]
    report = context.report
    if loose and blocks:
        report.error(
            "E206",
            f"robot {rid} has both `start/item/goal` and `task` blocks",
            loose[0].span,
            "put every task in its own `task { start .. item .. goal .. }`",
        )
        return ()
    if not loose and not blocks:
        report.error("E205", f"robot {rid} has no task", span, "add `start CELL item CELL goal CELL`")
        return ()
    groups = [(tuple(loose), span)] if loose else [(b.items, b.span) for b in blocks]
    tasks = [_task(rid, parts, at, context) for parts, at in groups]
    return tuple(t for t in tasks if t is not None)


def _task(rid: int, parts: tuple[TaskPart, ...], span: Span, context: RobotContext) -> Task | None:
    found: dict[str, tuple[int | None, Span]] = {}
    first: dict[str, Span] = {}
    for part in parts:
        if part.key in found:
            context.report.error(
                "E110", f"`{part.key}` is given twice", part.span, notes=((first[part.key], "first given here"),)
            )
            continue
        found[part.key] = (context.values.number(part.cell), part.cell.span)
        first[part.key] = part.span
    missing = [k for k in ("start", "goal") if k not in found]
    if missing:
        context.report.error(
            "E204",
            f"robot {rid}'s task has no {' and no '.join(missing)}",
            span,
            "a task is `start CELL goal CELL`, with `item CELL` between to fetch an item",
        )
        return None
    start, goal = found["start"][0], found["goal"][0]
    rack = found["item"][0] if "item" in found else None
    if start is None or goal is None or ("item" in found and rack is None):  # a bad constant, already reported
        return None
    task = Task(start, rack, goal, span)
    if context.warehouse is not None:
        check_task(rid, task, {k: s for k, (_, s) in found.items()}, context.warehouse, context.report)
    return task


def check_task(rid: int, task: Task, at: dict[str, Span], w: Warehouse, report: Report) -> None:
    """Cells in the grid, the item (when there is one) a rack, start and goal
    free, everything reachable."""
    size = w.rows * w.cols
    ok = all(grid.in_grid(cell, size, at[key], report, key) for key, cell in task.stops)
    if not ok:
        return
    for key in ("start", "goal"):
        cell = getattr(task, key)
        if not w.is_free(cell):
            kind = "a storage rack" if cell in w.rack_cells else "blocked"
            report.error("E304", f"robot {rid}'s {key} {cell} is {kind}", at[key], "robots start and end on free cells")
            ok = False
    item = task.item
    if item is None:
        if ok and not w.connected(task.start, task.goal):
            report.error(
                "E303",
                f"robot {rid} cannot get from its start {task.start} to its goal {task.goal}",
                at["goal"],
                "racks and blocked cells wall it in",
            )
        return
    if item not in w.rack_cells:
        racks = sorted(w.rack_cells)
        near = min(racks, key=lambda r: (abs(r - item), r)) if racks else None
        report.error(
            "E302",
            f"robot {rid}'s item {item} is not a storage cell",
            at["item"],
            f"the nearest storage cell is {near}" if near is not None else "add `storage CELLS` to the warehouse",
        )
        return
    if ok:
        _paths(rid, task.start, item, task.goal, at, w, report)


def _paths(rid: int, start: int, item: int, goal: int, at: dict[str, Span], w: Warehouse, report: Report) -> None:
    """The robot can reach rack ``item`` on its entry side and its goal from the other side."""
    entry, _, leave = w.rack_passage(item)
    rack = w.rack(item)
    assert rack is not None, f"check_task found {item} among the racks"
    side = rack.entry
    for cell, what in ((entry, f"entered from the {side}"), (leave, "left on the other side")):
        if cell is None or not w.is_free(cell):
            reason = "the grid ends there" if cell is None else f"cell {cell} is not free"
            report.error(
                "E307",
                f"rack {item} cannot be {what}: {reason}",
                at["item"],
                "change the rack's side with `storage CELL from SIDE`",
            )
            return
    assert entry is not None and leave is not None, "the loop above returns when either is off the grid"
    if not w.connected(start, entry):
        report.error(
            "E303",
            f"robot {rid} cannot get from its start {start} to cell {entry}, where it enters rack {item}",
            at["item"],
            "racks and blocked cells wall it in",
        )
    elif not w.connected(leave, goal):
        report.error(
            "E303",
            f"robot {rid} cannot get from rack {item} (leaving at {leave}) to its goal {goal}",
            at["goal"],
            "racks and blocked cells wall it in",
        )
