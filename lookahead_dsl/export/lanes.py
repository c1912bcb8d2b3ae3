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
>>> lane_marks(w)[0]
LaneMark(arrow='→', row=1.0, col=0.5, direction='east', first=5, last=6)
"""

from __future__ import annotations

from typing import NamedTuple

from ..semantics.model import Warehouse
from ..semantics.options import DIRECTIONS, Direction

ARROWS = {"north": "↑", "east": "→", "south": "↓", "west": "←"}


class LaneMark(NamedTuple):
    """The arrow of one run of lane cells, at the run's middle (0-based row
    and column, fractional for a run of an even length)."""

    arrow: str
    row: float
    col: float
    direction: Direction
    first: int
    last: int


def lane_arrows(w: Warehouse) -> dict[int, str]:
    """Cell -> the arrows of the lanes that hold it (north, east, south, west order)."""
    ways: dict[int, set[str]] = {}
    for lane in w.lanes:
        for c in lane.cells:
            ways.setdefault(c, set()).add(lane.direction)
    return {c: "".join(ARROWS[d] for d in DIRECTIONS if d in ds) for c, ds in sorted(ways.items())}


def numbered(cell: int, arrows: dict[int, str]) -> str:
    """A cell's number, and the arrows of its lanes after it."""
    arrow = arrows.get(cell)
    return f"{cell} {arrow}" if arrow else str(cell)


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


def lane_marks(w: Warehouse) -> list[LaneMark]:
    """One mark per run of :func:`lane_runs`, at the run's middle."""
    out = []
    for direction, first, last in lane_runs(w):
        (r0, c0), (r1, c1) = w.coords(first), w.coords(last)
        out.append(LaneMark(ARROWS[direction], (r0 + r1) / 2, (c0 + c1) / 2, direction, first, last))
    return out
