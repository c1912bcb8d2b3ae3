"""The warehouse block: its grid, areas, racks and blocked cells.

Which cells are free, reachable or beside a rack are methods of
:class:`~lookahead_dsl.semantics.model.Warehouse`.
"""

from __future__ import annotations

from ..diagnostics import Span
from ..syntax.nodes import Blocked, Delivery, Grid, Oneway, Storage, Waiting, WarehouseStmt
from .model import MOVES, Lane, Rack, Warehouse
from .options import DIRECTIONS, Direction, spelled
from .report import Report
from .values import Values

# The largest grid: `lookahead check` builds every robot's model, and a task
# whose paths cross a grid this size is checked within seconds and a few
# hundred MB (docs/language.md gives the figures); 1000 x 1000 took minutes
# and gigabytes.
MAX_CELLS = 65_536
_Single = Grid | Waiting | Delivery


def warehouse(block: WarehouseStmt, values: Values, report: Report) -> Warehouse | None:
    """The :class:`Warehouse` of a ``warehouse { ... }`` block, or None if unusable."""
    singles: dict[str, _Single] = {}
    for item in block.items:
        if isinstance(item, (Grid, Waiting, Delivery)):
            key = _KEYS[type(item)]
            if key in singles:
                report.error(
                    "E110", f"`{key}` is given twice", item.span, notes=((singles[key].span, "first given here"),)
                )
                continue
            singles[key] = item
    grid = singles.get("grid")
    dims = _grid(grid if isinstance(grid, Grid) else None, block.span, values, report)
    if dims is None:
        return None
    rows, cols = dims
    size = rows * cols
    waiting = _area(singles.get("waiting"), values)
    delivery = _area(singles.get("delivery"), values)
    _areas(0 if waiting is None else waiting, delivery, size, singles, report)
    racks, blocked = _racks(block, size, values, report)
    return Warehouse(
        rows,
        cols,
        0 if waiting is None else waiting,
        delivery,
        tuple(racks),
        frozenset(blocked),
        block.span,
        _lanes(block, size, values, report),
    )


_KEYS: dict[type, str] = {Grid: "grid", Waiting: "waiting", Delivery: "delivery"}


def _grid(item: Grid | None, at: Span, values: Values, report: Report) -> tuple[int, int] | None:
    if item is None:
        report.error("E305", "the warehouse has no grid", at, "add `grid ROWS x COLUMNS`, e.g. `grid 7 x 10`")
        return None
    rows, cols = values.number(item.rows), values.number(item.cols)
    if rows is None or cols is None:
        return None
    if rows < 1 or cols < 1:
        report.error("E305", f"a {rows} x {cols} grid has no cells", item.span, "rows and columns start at 1")
        return None
    if rows * cols > MAX_CELLS:
        report.error(
            "E305",
            f"a {rows} x {cols} grid has {rows * cols:,} cells, more than the {MAX_CELLS:,} a warehouse may have",
            item.span,
            "256 x 256 is the largest square grid",
        )
        return None
    return rows, cols


def _area(item: _Single | None, values: Values) -> int | None:
    """The cell of ``waiting N`` or ``delivery N`` (None: not given, or a bad constant)."""
    if not isinstance(item, (Waiting, Delivery)):
        return None
    return values.number(item.cell)


def _areas(waiting: int, delivery: int | None, size: int, singles: dict[str, _Single], report: Report) -> None:
    for key, value in (("waiting", waiting), ("delivery", delivery)):
        item = singles.get(key)
        if value is not None and 1 <= value <= size and isinstance(item, (Waiting, Delivery)):
            report.error(
                "E306",
                f"the {key} area {value} is a grid cell (cells are 1..{size})",
                item.cell.span,
                f"use a number outside the grid, e.g. {0 if key == 'waiting' else size + 1}",
            )
    given = singles.get("delivery")
    if delivery is not None and delivery == waiting and isinstance(given, Delivery):
        report.error(
            "E306",
            f"the waiting area and the delivery are both {waiting}",
            given.cell.span,
            f"the delivery is usually {size + 1}",
        )


def _racks(block: WarehouseStmt, size: int, values: Values, report: Report) -> tuple[list[Rack], set[int]]:
    racks: dict[int, Rack] = {}
    where: dict[int, Span] = {}
    blocked: set[int] = set()
    for item in block.items:
        if not isinstance(item, (Storage, Blocked)):
            continue
        for cell, span in values.cells(item.cells):
            if not in_grid(cell, size, span, report):
                continue
            if cell in where:
                report.error("E308", f"cell {cell} is listed twice", span, notes=((where[cell], "first listed here"),))
                continue
            where[cell] = span
            if isinstance(item, Blocked):
                blocked.add(cell)
            else:
                racks[cell] = Rack(cell, _entry(item))
    return sorted(racks.values(), key=lambda r: r.cell), blocked


def _lanes(block: WarehouseStmt, size: int, values: Values, report: Report) -> tuple[Lane, ...]:
    """The ``oneway`` lanes; E310 for a cell in lanes of opposite directions
    (no robot could cross it along that axis)."""
    lanes: list[Lane] = []
    ways: dict[int, dict[Direction, Span]] = {}  # cell -> the lanes' directions that hold it
    for item in block.items:
        if not isinstance(item, Oneway):
            continue
        direction = spelled(item.direction.text, DIRECTIONS, item.direction.span)
        back = tuple(-x for x in MOVES[direction])
        cells: set[int] = set()
        for cell, span in values.cells(item.cells):
            if not in_grid(cell, size, span, report):
                continue
            held = ways.setdefault(cell, {})
            other = next((d for d in held if MOVES[d] == back), None)
            if other is not None:
                report.error(
                    "E310",
                    f"cell {cell} is in a lane {direction} and in a lane {other}",
                    span,
                    f"no robot could go {direction} or {other} through it: leave it out of one of the lanes",
                    notes=((held[other], f"in the lane {other} here"),),
                )
                continue
            held.setdefault(direction, span)
            cells.add(cell)
        lanes.append(Lane(direction, frozenset(cells), item.span))
    return tuple(lanes)


def _entry(item: Storage) -> Direction:
    """The side a rack is entered from: ``from SIDE``, north by default."""
    return "north" if item.entry is None else spelled(item.entry.text, DIRECTIONS, item.entry.span)


def in_grid(cell: int, size: int, span: Span, report: Report, what: str = "cell") -> bool:
    """True for a grid cell; E301 otherwise."""
    if 1 <= cell <= size:
        return True
    report.error(
        "E301",
        f"{what} {cell} is outside the grid (cells are 1..{size})",
        span,
        f"grid cells are numbered 1..{size} row by row from the top left; the waiting area and "
        "the delivery are not grid cells (`waiting N` and `delivery N` name them)",
    )
    return False
