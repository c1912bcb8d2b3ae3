"""One-way lanes (``oneway`` in the warehouse block) in the warehouse pictures.

The numbered picture puts the lane's arrow beside a lane cell's number; the
overview of a large grid draws one arrow per run of lane cells along the
lane (a row run for an east or west lane, a column run for a north or south
one), over the cells.

>>> from lookahead_dsl.semantics.model import Lane, Warehouse
>>> w = Warehouse(3, 4, lanes=(Lane("east", frozenset({5, 6, 8})), Lane("south", frozenset({2, 6}))))
>>> lane_runs(w)
[('east', 5, 6), ('east', 8, 8), ('south', 2, 6)]
>>> lane_arrows(w)[6]
'→↓'
"""

from __future__ import annotations

from ..semantics.model import Warehouse
from ..semantics.options import Direction

ARROWS = {"north": "↑", "east": "→", "south": "↓", "west": "←"}
_ORDER = ("north", "east", "south", "west")


def lane_arrows(w: Warehouse) -> dict[int, str]:
    """Cell -> the arrows of the lanes that hold it (north, east, south, west order)."""
    ways: dict[int, set[str]] = {}
    for lane in w.lanes:
        for c in lane.cells:
            ways.setdefault(c, set()).add(lane.direction)
    return {c: "".join(ARROWS[d] for d in _ORDER if d in ds) for c, ds in sorted(ways.items())}


def lane_runs(w: Warehouse) -> list[tuple[Direction, int, int]]:
    """(direction, first cell, last cell) for each run of a lane's cells
    that follow one another along it (in one row for an east or west lane,
    one column for a north or south one), lane by lane, by first cell."""
    out: list[tuple[Direction, int, int]] = []
    for lane in w.lanes:
        step = 1 if lane.direction in ("east", "west") else w.cols
        seen: set[int] = set()
        for first in sorted(lane.cells):
            if first in seen:
                continue
            last = first
            while last + step in lane.cells and (step != 1 or last % w.cols != 0):
                last += step
            seen.update(range(first, last + 1, step))
            out.append((lane.direction, first, last))
    return out
