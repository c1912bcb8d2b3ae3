"""The warehouse block: its grid, areas, racks and blocked cells.

Which cells are free, reachable or beside a rack are methods of
:class:`~lookahead_dsl.semantics.model.Warehouse`.
"""

from __future__ import annotations

from ..diagnostics import Span
from ..syntax.tree import Block, Item
from .model import Rack, Warehouse
from .report import Report
from .values import Values

# The largest grid: `lookahead check` builds every robot's model, and a task
# whose paths cross a grid this size is checked within seconds and a few
# hundred MB (docs/language.md gives the figures); 1000 x 1000 took minutes
# and gigabytes.
MAX_CELLS = 65_536


def warehouse(block: Block, values: Values, report: Report) -> Warehouse | None:
    """The :class:`Warehouse` of a ``warehouse { ... }`` block, or None if unusable."""
    singles: dict[str, Item] = {}
    for item in block.items:
        if item.key in ("grid", "waiting", "delivery"):
            if item.key in singles:
                report.error("E110", f"`{item.key}` is given twice", item.span,
                             notes=((singles[item.key].span, "first given here"),))
                continue
            singles[item.key] = item
    dims = _grid(singles.get("grid"), block.span, values, report)
    if dims is None:
        return None
    rows, cols = dims
    size = rows * cols
    waiting = _single(singles.get("waiting"), 0, values)
    delivery = _single(singles.get("delivery"), None, values)
    _areas(waiting, delivery, size, singles, report)
    racks, blocked = _racks(block, size, values, report)
    return Warehouse(rows, cols, waiting, delivery, tuple(racks), frozenset(blocked), block.span)


def _grid(item: Item | None, at: Span, values: Values, report: Report) -> tuple[int, int] | None:
    if item is None:
        report.error("E305", "the warehouse has no grid", at, "add `grid ROWS x COLUMNS`, e.g. `grid 7 x 10`")
        return None
    rows, cols = (values.number(n) for n in item.args)
    if rows is None or cols is None:
        return None
    if rows < 1 or cols < 1:
        report.error("E305", f"a {rows} x {cols} grid has no cells", item.span, "rows and columns start at 1")
        return None
    if rows * cols > MAX_CELLS:
        report.error("E305", f"a {rows} x {cols} grid has {rows * cols:,} cells, more than the {MAX_CELLS:,} "
                     "a warehouse may have", item.span, "256 x 256 is the largest square grid")
        return None
    return rows, cols


def _single(item: Item | None, default, values: Values):
    if item is None:
        return default
    value = values.number(item.args[0])
    return default if value is None else value


def _areas(waiting: int, delivery: int | None, size: int, singles: dict[str, Item], report: Report) -> None:
    for key, value in (("waiting", waiting), ("delivery", delivery)):
        if value is not None and 1 <= value <= size and key in singles:
            report.error("E306", f"the {key} area {value} is a grid cell (cells are 1..{size})",
                         singles[key].args[0].span,
                         f"use a number outside the grid, e.g. {0 if key == 'waiting' else size + 1}")
    if delivery is not None and delivery == waiting and "delivery" in singles:
        report.error("E306", f"the waiting area and the delivery are both {waiting}",
                     singles["delivery"].args[0].span, f"the delivery is usually {size + 1}")


def _racks(block: Block, size: int, values: Values, report: Report):
    racks: dict[int, Rack] = {}
    where: dict[int, Span] = {}
    blocked: set[int] = set()
    for item in block.items:
        if item.key not in ("storage", "blocked"):
            continue
        for cell, span in values.cells(item.args[0]):
            if not in_grid(cell, size, span, report):
                continue
            if cell in where:
                report.error("E308", f"cell {cell} is listed twice", span, notes=((where[cell], "first listed here"),))
                continue
            where[cell] = span
            if item.key == "blocked":
                blocked.add(cell)
            else:
                entry = item.args[1].text if item.args[1] is not None else "north"
                racks[cell] = Rack(cell, entry)
    return sorted(racks.values(), key=lambda r: r.cell), blocked


def in_grid(cell: int, size: int, span: Span, report: Report, what: str = "cell") -> bool:
    """True for a grid cell; E301 otherwise."""
    if 1 <= cell <= size:
        return True
    report.error("E301", f"{what} {cell} is outside the grid (cells are 1..{size})", span)
    return False

