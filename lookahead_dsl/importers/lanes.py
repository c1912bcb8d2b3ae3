"""One-way corridors for an imported map (``lookahead import movingai --lanes``).

A *corridor cell* is a free cell of the rectangle whose two neighbours
across the corridor are obstacles or off the rectangle: north and south for
a row corridor, west and east for a column corridor.  The corridor cells of
one row are that row's lane, those of one column that column's lane.  Lanes
alternate along each axis: the first row that has corridor cells (from the
top) runs east, the next west, and so on; the first column (from the left)
runs south, the next north.  Robots then never meet head on in a corridor
one cell wide, at the price of longer ways round for some of them.

>>> from lookahead_dsl.importers.movingai import parse_map
>>> grid = parse_map("type octile\\nheight 3\\nwidth 4\\nmap\\n....\\n.@@.\\n....\\n", "ring.map")
>>> corridor_lanes(grid.is_free, 0, 0, 3, 2)
[('east', [(1, 0), (2, 0)]), ('west', [(1, 2), (2, 2)]), ('south', [(0, 1)]), ('north', [(3, 1)])]
"""

from __future__ import annotations

from typing import Callable

from ..semantics.options import Direction

ROW_WAYS: tuple[Direction, Direction] = ("east", "west")
COLUMN_WAYS: tuple[Direction, Direction] = ("south", "north")


def corridor_lanes(
    free: Callable[[int, int], bool], x0: int, y0: int, x1: int, y1: int
) -> list[tuple[Direction, list[tuple[int, int]]]]:
    """The lanes of the rectangle (x0, y0)-(x1, y1), both corners included:
    (direction, corridor cells as (x, y)) per row, then per column."""

    def blocked(x: int, y: int) -> bool:
        return not (x0 <= x <= x1 and y0 <= y <= y1) or not free(x, y)

    out: list[tuple[Direction, list[tuple[int, int]]]] = []
    rows = []
    for y in range(y0, y1 + 1):
        cells = [(x, y) for x in range(x0, x1 + 1) if free(x, y) and blocked(x, y - 1) and blocked(x, y + 1)]
        if cells:
            rows.append(cells)
    out += [(ROW_WAYS[k % 2], cells) for k, cells in enumerate(rows)]
    columns = []
    for x in range(x0, x1 + 1):
        cells = [(x, y) for y in range(y0, y1 + 1) if free(x, y) and blocked(x - 1, y) and blocked(x + 1, y)]
        if cells:
            columns.append(cells)
    out += [(COLUMN_WAYS[k % 2], cells) for k, cells in enumerate(columns)]
    return out
