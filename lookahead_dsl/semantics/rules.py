"""Mutual exclusion, changes during a run, and the checks across robots."""

from __future__ import annotations

from ..diagnostics import Span
from ..syntax.nodes import (
    Arrive,
    BlockCells,
    CalibrationBlock,
    ChangeStmt,
    Fail,
    MutexStmt,
    Num,
    RobotToken,
    SchemeBlock,
    TaskBlock,
    TaskPart,
)
from . import grid, robots
from .model import DIRECTIONS, Change, Mutex, Robot, Task
from .options import FAIL_MODES, FailMode, spelled
from .robots import RobotContext


def unknown_robot(rid: Num, context: RobotContext) -> None:
    known = ", ".join(str(r) for r in sorted(set(context.known) | set(context.arrivals))) or "none"
    context.report.error(
        "E201",
        f"unknown robot {rid.literal} (robots are {known})",
        rid.span,
        f"declare it: `robot {rid.literal} {{ start CELL item CELL goal CELL }}`",
    )


def mutex(statement: MutexStmt, context: RobotContext, names: dict[str, Span]) -> Mutex | None:
    """``mutex [NAME] cells [except] CELLS [robots IDS]``, or ``zone`` in
    place of ``cells`` and ``capacity K``: one mechanism, a cells rule being
    a zone per cell of capacity 1."""
    w, report = context.warehouse, context.report
    name = statement.name.text if statement.name is not None else None
    if statement.name is not None and name is not None:
        if name in names:
            report.error(
                "E105",
                f"mutex rule `{name}` is defined twice",
                statement.name.span,
                notes=((names[name], "first defined here"),),
            )
        names.setdefault(name, statement.name.span)
    rids = None
    if statement.robots is not None:
        for rid in statement.robots:
            if rid.literal not in context.known and rid.literal not in context.arrivals:
                unknown_robot(rid, context)
        rids = frozenset(r.literal for r in statement.robots)
    if w is None:
        context.values.cells(statement.cells, {"waiting": 0, "delivery": 0})  # still report unknown constants
        return None
    size = w.rows * w.cols
    areas = {"waiting": w.waiting, "delivery": w.delivery_cell}
    listed = set()
    for cell, span in context.values.cells(statement.cells, areas):
        if cell in areas.values() or grid.in_grid(cell, size, span, report):
            listed.add(cell)
    if statement.exclude:
        rest = listed - set(areas.values())
        cells = frozenset(range(1, size + 1)) - rest if rest else None
    else:
        cells = frozenset(listed) if listed else None
    capacity = _capacity(statement, context)
    if capacity is None:
        return None
    _capacity_binds(statement, capacity, rids, context)
    return Mutex(cells, rids, name, statement.span, capacity, statement.capacity is not None)


def _capacity_binds(statement: MutexStmt, capacity: int, rids: frozenset[int] | None, context: RobotContext) -> None:
    """W009 when a zone's ``capacity K`` is at least the number of robots that
    may enter it (those the rule names, else every robot of the spec, arrivals
    included): the zone then never holds a robot back."""
    if statement.capacity is None:
        return
    robots = set(context.known) | set(context.arrivals)
    whose = "the rule names" if rids is not None else "the spec has"
    n = len(robots & rids) if rids is not None else len(robots)
    if n == 0 or capacity < n:
        return
    context.report.warning(
        "W009",
        f"capacity {capacity} is not below the {n} robot{'s' if n != 1 else ''} {whose}: the zone never holds one back",
        statement.capacity.span,
        f"a capacity of at most {n - 1} limits them" if n > 1 else "with one robot a zone rule limits nothing",
    )


def _capacity(statement: MutexStmt, context: RobotContext) -> int | None:
    """A zone's ``capacity K`` (1 for a cells rule); None when it is bad."""
    if statement.capacity is None:
        return 1
    k = context.values.number(statement.capacity)
    if k is not None and k < 1:
        context.report.error(
            "E113",
            f"a zone's capacity must be at least 1, not {k}",
            statement.capacity.span,
            "`capacity 1` lets one robot into the zone at a time",
        )
        return None
    return k


def change(statement: ChangeStmt, context: RobotContext, failed: dict[int, int]) -> list[Change]:
    """``at step K robot N {...}`` / ``fail robot N [remove|obstacle]`` / ``block CELLS``."""
    step = context.values.number(statement.step)
    what = statement.what
    if step is None:
        return []
    if isinstance(what, Arrive):
        return _arrive(step, what, statement.span, context)
    if isinstance(what, Fail):
        return _fail(step, what, statement.span, context, failed)
    return _block(step, what, statement.span, context)


def _arrive(step: int, what: Arrive, span: Span, context: RobotContext) -> list[Change]:
    rid = what.id
    if rid.literal < 1:
        context.report.error("E203", f"robot {rid.literal}: robot numbers start at 1", rid.span)
        return []
    exists = rid.literal in context.known or rid.literal in context.arrived
    context.arrived.add(rid.literal)
    if exists:
        for item in what.items:
            if not isinstance(item, (TaskBlock, TaskPart)):
                context.report.error(
                    "E501",
                    f"robot {rid.literal} already exists: its `{_word(item)}` belongs where it is first declared",
                    item.span,
                    "an arrival for an existing robot only adds tasks",
                )
    robot = robots.robot_body(rid.literal, what.items, what.span, span, context)
    return [Change(step, "arrive", robot=robot, robot_id=rid.literal, span=span)]


def _word(item: SchemeBlock | CalibrationBlock | RobotToken) -> str:
    """The keyword an item of a robot's body starts with."""
    return "token" if isinstance(item, RobotToken) else item.kind


def _fail(step: int, what: Fail, span: Span, context: RobotContext, failed: dict[int, int]) -> list[Change]:
    rid = what.id
    mode = _fail_mode(what)
    if rid.literal not in context.known and rid.literal not in context.arrivals:
        unknown_robot(rid, context)
        return []
    arrives = context.arrivals.get(rid.literal)
    if rid.literal not in context.known and arrives is not None and arrives > step:
        context.report.error(
            "E502", f"robot {rid.literal} cannot fail at step {step}: it arrives at step {arrives}", rid.span
        )
        return []
    if rid.literal in failed:
        context.report.error("E502", f"robot {rid.literal} has already failed at step {failed[rid.literal]}", rid.span)
        return []
    failed[rid.literal] = step
    return [Change(step, "fail", robot_id=rid.literal, mode=mode, span=span)]


def _fail_mode(what: Fail) -> FailMode:
    """``remove`` or ``obstacle`` (the default)."""
    return "obstacle" if what.mode is None else spelled(what.mode.text, FAIL_MODES, what.mode.span)


def _block(step: int, what: BlockCells, span: Span, context: RobotContext) -> list[Change]:
    w = context.warehouse
    if w is None:
        return []
    out = []
    for cell, at in context.values.cells(what.cells):
        if not grid.in_grid(cell, w.rows * w.cols, at, context.report):
            continue
        if cell in w.rack_cells or cell in w.blocked:
            kind = "a storage rack" if cell in w.rack_cells else "blocked from the start"
            context.report.error("E503", f"cell {cell} is {kind}; only a free cell can become blocked", at)
            continue
        out.append(Change(step, "block", cell=cell, span=span))
    return out


def event_clashes(all_robots: list[Robot], context: RobotContext) -> None:
    """No two moves of different robots may share an event number."""
    owner: dict[int, int] = {}
    for r in sorted(all_robots, key=lambda r: r.id):
        s = r.events if r.events is not None else context.scheme
        shared: dict[int, list[int]] = {}
        for d in DIRECTIONS:
            label = s.label(r.id, d)
            if owner.get(label, r.id) != r.id:
                shared.setdefault(owner[label], []).append(label)
            owner.setdefault(label, r.id)
        for other, labels in sorted(shared.items()):
            shown = ", ".join(map(str, labels))
            context.report.error(
                "E208",
                f"robot {r.id}'s events {shown} are also robot {other}'s",
                r.span,
                "change one robot's `events { ... }` so every move has its own number",
            )


def shared_places(all_robots: list[Robot], context: RobotContext) -> None:
    """Warn when two robots share a start or a goal: their parking spots coincide."""
    for key, code in (("start", "W001"), ("goal", "W002")):
        first: dict[int, tuple[int, Task]] = {}
        for r in all_robots:
            for t in r.tasks:
                cell = getattr(t, key)
                if cell in first and first[cell][0] != r.id:
                    other, task = first[cell]
                    spot = "parking spots" if key == "start" else "delivery spots"
                    notes = ((task.span, f"robot {other}'s task"),) if task.span is not None else ()
                    context.report.warning(
                        code,
                        f"robots {other} and {r.id} both have {key} {cell}: their {spot} coincide",
                        t.span,
                        notes=notes,
                    )
                first.setdefault(cell, (r.id, t))
