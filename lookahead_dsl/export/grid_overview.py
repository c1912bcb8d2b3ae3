"""The warehouse picture for grids too large for numbered cells (DOT text).

On a MovingAI map of 161 x 63 cells with a thousand robots, numbered cells,
badges and one arrow per robot move would be unreadable (and take Graphviz
minutes), so :func:`overview_dot` draws instead:

- cells a few points wide, without numbers: blocked cells grey and racks
  dark, in runs along each row (one box per run);
- the path load of each free cell: how many robots have it on one of
  their paths, in shades of one colour (:class:`ShadeScale`);
- an arrow over each run of ``oneway`` lane cells (:mod:`.lanes`);
- each robot's start as a dot and its goal as a small square, in its colour;
- cell numbers on the margins: the first cell of every fifth row on the
  left, column offsets every tenth column on top (cell = row's number +
  offset);
- a legend: the marks, the shades and their counts, and the robots' tasks
  when there are at most :data:`LISTED` robots.

The text is deterministic (sorted, no ids).
"""

from __future__ import annotations

import bisect
import math
import re
from typing import Iterable, Sequence

from ..semantics.model import Model, Warehouse
from ..warehouse.robots import RobotModel
from .lanes import ARROWS, lane_marks
from .palette import BAND, BLOCKED, RACK, colour_of_robot

# Largest picture of the cells, in points; a cell is 4 to 24 points wide.
MAX_WIDTH, MAX_HEIGHT = 2400.0, 1600.0
LISTED = 20  # list the tasks of at most this many robots in the legend
# Path-load shades, lightest first; each holds about as many cells as the
# next (see :func:`shade_scale`), the darkest mid-blue so that marks show.
SHADES = ("#dbe9f6", "#c6dbef", "#a9cce4", "#85bcdb", "#6baed6", "#4a98c9", "#2f7fbd")
LABEL_PT = 11.0


def cell_pitch(warehouse: Warehouse) -> float:
    """Points between cell centres: the grid fills at most MAX_WIDTH x MAX_HEIGHT."""
    return max(4.0, min(24.0, MAX_WIDTH / warehouse.cols, MAX_HEIGHT / warehouse.rows))


def overview_dot(model: Model, robots: Sequence[RobotModel]) -> str:
    """DOT text of the overview picture (see the module docstring); render
    with ``neato -n2``."""
    w = model.warehouse
    if w is None:
        raise ValueError("the model has no warehouse")
    pitch = cell_pitch(w)
    load = path_load(w, robots)
    scale = ShadeScale(load.values())
    lines = [
        "digraph warehouse {",
        '  graph [bgcolor="white", pad="0.3", outputorder="edgesfirst"];',
        '  node [shape="box", style="filled", fixedsize="true", label="", penwidth="0", fontname="Helvetica"];',
    ]
    for row in range(w.rows):
        lines += _row_runs(w, row, pitch, load, scale)
    lines += _lanes(w, pitch)
    lines += _marks(w, robots, pitch)
    lines += _margins(w, pitch)
    lines += _bands(w, pitch)
    lines.append(_legend(w, robots, pitch, load, scale))
    lines.append("}")
    return "\n".join(lines) + "\n"


def path_load(w: Warehouse, robots: Sequence[RobotModel]) -> dict[int, int]:
    """Grid cell -> how many of ``robots`` have it on their paths."""
    load: dict[int, int] = {}
    size = w.rows * w.cols
    for rm in robots:
        for cell in set(rm.cells):
            if 1 <= cell <= size:
                load[cell] = load.get(cell, 0) + 1
    return load


class ShadeScale:
    """Path load -> shade: the free cells on some robot's paths split into
    about equal parts by their load (quantiles), so the picture shows where
    the load is high for this fleet, whatever its size.

    >>> scale = ShadeScale([1, 1, 2, 3, 5, 8, 13, 40])
    >>> scale.highs, scale.shade(0), scale.shade(40) == SHADES[-1]
    ([1, 2, 3, 5, 8, 13, 40], 'white', True)
    """

    def __init__(self, loads: Iterable[int]) -> None:
        values = sorted(v for v in loads if v > 0)
        n = len(SHADES)
        self.highs = sorted({values[math.ceil(len(values) * i / n) - 1] for i in range(1, n + 1)}) if values else []

    def _colour(self, band: int) -> str:
        """The shade of band ``band``: fewer bands than shades spread over them."""
        last = len(self.highs) - 1
        return SHADES[round(band * (len(SHADES) - 1) / last) if last else len(SHADES) // 2]

    def shade(self, count: int) -> str:
        if count <= 0 or not self.highs:
            return "white"
        return self._colour(min(bisect.bisect_left(self.highs, count), len(self.highs) - 1))

    def bands(self) -> list[tuple[str, str]]:
        """(shade, "low–high") for each band, lightest first."""
        out, low = [], 1
        for band, high in enumerate(self.highs):
            out.append((self._colour(band), str(low) if low == high else f"{low}–{high}"))
            low = high + 1
        return out


def _at(w: Warehouse, pitch: float, row: float, col: float) -> str:
    """A pinned position for the centre of (row, col), row 0 at the top."""
    return f'"{(col + 0.5) * pitch:.1f},{(w.rows - row - 0.5) * pitch:.1f}!"'


def _fill(w: Warehouse, cell: int, load: dict[int, int], scale: ShadeScale) -> str:
    if cell in w.rack_cells:
        return RACK
    if cell in w.blocked:
        return BLOCKED
    return scale.shade(load.get(cell, 0))


def _row_runs(w: Warehouse, row: int, pitch: float, load: dict[int, int], scale: ShadeScale) -> list[str]:
    """One box per run of cells of one fill along ``row``."""
    out = []
    col = 0
    while col < w.cols:
        first = row * w.cols + col + 1
        fill = _fill(w, first, load, scale)
        end = col
        while end + 1 < w.cols and _fill(w, first + end + 1 - col, load, scale) == fill:
            end += 1
        width = (end - col + 1) * pitch / 72
        pos = _at(w, pitch, row, (col + end) / 2)
        out.append(
            f'  r{first} [pos={pos}, width="{width:.3f}", height="{pitch / 72:.3f}", '
            f'fillcolor="{fill}", tooltip="cells {first}..{first + end - col}"];'
        )
        col = end + 1
    return out


def _lanes(w: Warehouse, pitch: float) -> list[str]:
    """One arrow per run of ``oneway`` lane cells, drawn over the cells at the
    run's middle."""
    out = []
    for k, m in enumerate(lane_marks(w)):
        out.append(
            f'  lane{k} [shape="plaintext", style="", pos={_at(w, pitch, m.row, m.col)}, '
            f'width="{pitch / 72:.3f}", height="{pitch / 72:.3f}", label="{m.arrow}", '
            f'fontsize="{pitch * 0.9:.1f}", fontcolor="#444444", tooltip="one-way {m.direction}, cells {m.first}..{m.last}"];'
        )
    return out


def _marks(w: Warehouse, robots: Sequence[RobotModel], pitch: float) -> list[str]:
    """Each robot's start (a dot) and goal (a small square), in its colour."""
    out = []
    side = pitch * 0.7 / 72
    for rm in robots:
        colour = colour_of_robot(rm.robot)
        first, last = rm.tasks[0].start, rm.tasks[-1].goal
        for name, cell, shape in (("s", first, "circle"), ("g", last, "square")):
            row, col = w.coords(cell)
            # a dot filled in the colour with a white ring; a white square
            # framed in the colour: both show on every shade
            fill, ring = (colour, "white") if shape == "circle" else ("white", colour)
            what = "start" if name == "s" else "goal"
            out.append(
                f'  {name}{rm.robot} [shape="{shape}", pos={_at(w, pitch, row, col)}, '
                f'width="{side:.3f}", height="{side:.3f}", fillcolor="{fill}", color="{ring}", '
                f'penwidth="1.2", tooltip="robot {rm.robot} {what} {cell}"];'
            )
    return out


def _margins(w: Warehouse, pitch: float) -> list[str]:
    """Row numbers (the first cell of every fifth row or more) left of the
    grid and column offsets (every tenth column or more) above it, spaced so
    that none overlap: rows at least 1.6 label heights apart, columns at
    least 3.5 label heights (a label is at most 7 characters)."""
    out = []
    every_row = 5 * math.ceil(1.6 * LABEL_PT / (5 * pitch))
    for row in range(0, w.rows, every_row):
        text = str(row * w.cols + 1)
        x = -(text_width(text, LABEL_PT) / 2 + 4)
        out.append(
            f'  row{row} [shape="plaintext", style="", fixedsize="false", '
            f'pos="{x:.1f},{(w.rows - row - 0.5) * pitch:.1f}!", label="{text}", '
            f'fontsize="{LABEL_PT:.0f}"];'
        )
    every_col = 10 * math.ceil(text_width("+" + str(w.cols), LABEL_PT) * 1.5 / (10 * pitch))
    for col in range(0, w.cols, every_col):
        out.append(
            f'  col{col} [shape="plaintext", style="", fixedsize="false", '
            f'pos="{(col + 0.5) * pitch:.1f},{w.rows * pitch + LABEL_PT:.1f}!", label="+{col}", '
            f'fontsize="{LABEL_PT:.0f}"];'
        )
    return out


def text_width(text: str, size: float) -> float:
    """About how wide ``text`` is in Helvetica at ``size`` points."""
    return 0.6 * size * len(text)


def _bands(w: Warehouse, pitch: float) -> list[str]:
    """The waiting area above the grid and the delivery below."""
    width = w.cols * pitch
    out = []
    for name, cell, y, text in (
        ("waiting", w.waiting, w.rows * pitch + 3.2 * LABEL_PT, "waiting area"),
        ("delivery", w.delivery_cell, -1.8 * LABEL_PT, "delivery"),
    ):
        out.append(
            f'  {name} [pos="{width / 2:.1f},{y:.1f}!", width="{width / 72:.3f}", '
            f'height="{1.8 * LABEL_PT / 72:.3f}", fillcolor="{BAND}", label="{cell} – {text}", '
            f'fontsize="{LABEL_PT + 1:.0f}"];'
        )
    return out


def _legend(w: Warehouse, robots: Sequence[RobotModel], pitch: float, load: dict[int, int], scale: ShadeScale) -> str:
    counts: dict[str, int] = {}
    for cell in w.free_cells():
        shade = scale.shade(load.get(cell, 0))
        counts[shade] = counts.get(shade, 0) + 1
    rows = [
        f'<TR><TD COLSPAN="2" ALIGN="LEFT"><B>{len(robots):,} robots on {w.rows} x {w.cols} cells</B></TD></TR>',
        '<TR><TD COLSPAN="2" ALIGN="LEFT">● start, □ goal, in the robot\'s colour</TD></TR>',
        '<TR><TD COLSPAN="2" ALIGN="LEFT">cell = row number (left) + column (top)</TD></TR>',
        '<TR><TD COLSPAN="2" ALIGN="LEFT">free cells, by the robots whose paths use them:</TD></TR>',
    ]
    for shade, text in [("white", "none")] + scale.bands():
        if counts.get(shade):
            rows.append(
                f'<TR><TD BGCOLOR="{shade}" BORDER="1">   </TD>'
                f'<TD ALIGN="LEFT">{text} ({counts[shade]:,} cells)</TD></TR>'
            )
    rows.append(f'<TR><TD BGCOLOR="{BLOCKED}" BORDER="1">   </TD><TD ALIGN="LEFT">blocked</TD></TR>')
    if w.racks:
        rows.append(f'<TR><TD BGCOLOR="{RACK}" BORDER="1">   </TD><TD ALIGN="LEFT">rack</TD></TR>')
    if w.lanes:
        ways = "".join(ARROWS[d] for d in ARROWS if any(lane.direction == d for lane in w.lanes))
        rows.append(f'<TR><TD>{ways}</TD><TD ALIGN="LEFT">one-way lanes ({len(w.lanes):,})</TD></TR>')
    if len(robots) <= LISTED:
        for rm in robots:
            tasks = "; ".join(" → ".join(str(c) for _, c in t.stops) for t in rm.tasks)
            rows.append(
                f'<TR><TD BGCOLOR="{colour_of_robot(rm.robot)}"><FONT COLOR="white">'
                f'<B>robot {rm.robot}</B></FONT></TD><TD ALIGN="LEFT">{tasks}</TD></TR>'
            )
    label = '<<TABLE BORDER="1" CELLBORDER="0" CELLSPACING="2" CELLPADDING="3">' + "".join(rows) + "</TABLE>>"
    # pos is the legend's centre: half its (estimated) width right of the grid
    longest = max(len(re.sub(r"<[^>]*>", "", row)) for row in rows)
    half = text_width("x" * longest, LABEL_PT + 1) / 2 + 12
    pos = f'"{w.cols * pitch + 24 + half:.1f},{w.rows * pitch / 2:.1f}!"'
    return (
        f'  legend [shape="plain", style="", fixedsize="false", pos={pos}, '
        f'fontsize="{LABEL_PT + 1:.0f}", label={label}];'
    )
