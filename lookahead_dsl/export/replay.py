"""A run replayed over the warehouse grid: a self-contained animated SVG.

The picture is laid out like ``lookahead render --grid`` (same palette from
:mod:`.palette`, same cell pitch, racks dark, blocked cells hatched, the
waiting band above and the delivery band below, path regions tinted and
item racks outlined in the robot's colour).  Each robot is a disc in its
colour labelled with its number; it rests on its cell for most of a step and
then glides to the next one (SMIL ``<animateTransform>``, one keyframe per
frame, no script).  At each step the moves the robot's model offers there
and the supervisor disabled are drawn as arrows in the robot's colour stopped
by a red bar, on the side of the cell they would leave by; a caption gives
the step, the cells, SUP(q), the enabled events and the fired one.
:mod:`.replay_page` wraps the same SVG in an HTML page with play/pause and
a step slider; :mod:`.replay_render` reads a trace of any form and picks the
picture.  Nothing depends on time or paths: the output is
deterministic.
"""

from __future__ import annotations

import html
from typing import Sequence

from ..online.trace import Trace
from ..semantics.model import Model, Warehouse
from ..warehouse.robots import RobotModel
from .grid import PITCH, item_colours, path_colours
from .lanes import lane_arrows, numbered
from .palette import BAND, BLOCKED, DISABLED, OUTLINE, RACK, colour_of_robot, tint
from .replay_frames import Frame, replay_frames
from .text_width import text_width

SIDE = 52
MARGIN = 24
BAND_H = 44
GAP = 28
LEGEND_W = 200  # the least room beside the grid for the legend
LEGEND_ROW = 26  # a robot's first line in the legend
LEGEND_LINE = 17  # each further task of the robot
LEGEND_TEXT = 72  # from the badge's left edge to the tasks
LEGEND_SIZE = 12  # the tasks' font size
CAPTION_SIZE = 15
STEP_SECONDS = 0.8
# Rest on the cell, then move quickly: the pace of each step's glide.
SPLINE = "0.8 0 0.95 1"


class ReplayGeometry:
    """Where things go on the replay picture of warehouse ``w``: the grid, the
    bands, the legend, each robot's disc, and the picture's size."""

    def __init__(
        self,
        w: Warehouse,
        ids: Sequence[int],
        legend: Sequence[tuple[RobotModel, list[str]]] = (),
        captions: Sequence[str] = (),
    ):
        self.w = w
        self.ids = list(ids)
        self.top = MARGIN + BAND_H + GAP
        self.grid_w = (w.cols - 1) * PITCH + SIDE
        self.grid_h = (w.rows - 1) * PITCH + SIDE
        self.delivery_y = self.top + self.grid_h + GAP
        self.legend_x = MARGIN + self.grid_w + 24
        # Room for the widest legend line and caption, and the legend's height.
        tasks = max((text_width(t, LEGEND_SIZE) for _, lines in legend for t in lines), default=0)
        caption = max((text_width(c, CAPTION_SIZE) for c in captions), default=0)
        extra = sum(len(lines) - 1 for _, lines in legend)
        self.legend_bottom = self.legend_y(len(legend), extra) + 24  # with the "move disabled" key
        self.width = max(
            2 * MARGIN + self.grid_w + LEGEND_W, self.legend_x + LEGEND_TEXT + tasks + MARGIN, MARGIN + caption + MARGIN
        )
        self.height = max(self.delivery_y + BAND_H + 60, self.legend_bottom + MARGIN)
        self.legend = list(legend)
        slots = max(len(self.ids), 1)
        self.spacing = min(40.0, (self.grid_w - 200) / slots)
        self.radius = min(16.0, self.spacing * 0.45)

    def legend_y(self, row: int, extra_lines: int) -> float:
        """The top of legend row ``row`` after ``extra_lines`` further task lines above it."""
        return self.top + row * LEGEND_ROW + extra_lines * LEGEND_LINE

    def cell_box(self, cell: int) -> tuple[float, float]:
        """Top-left corner of a grid cell."""
        r, c = self.w.coords(cell)
        return MARGIN + c * PITCH, self.top + r * PITCH

    def in_grid(self, cell: int) -> bool:
        return 1 <= cell <= self.w.rows * self.w.cols

    def centre(self, cell: int) -> tuple[float, float]:
        x, y = self.cell_box(cell)
        return x + SIDE / 2, y + SIDE / 2

    def disc(self, cell: int, rid: int) -> tuple[float, float]:
        """Where robot ``rid``'s disc sits when it is at ``cell``."""
        if self.in_grid(cell):
            x, y = self.centre(cell)
            return x + 4, y + 5
        slot = self.ids.index(rid) if rid in self.ids else 0
        x = MARGIN + 200 + (slot + 0.5) * self.spacing
        band_y = MARGIN if cell == self.w.waiting else self.delivery_y
        return x, band_y + BAND_H / 2


def _cell_rect(lay: ReplayGeometry, cell: int, users: list[str], items: dict[int, str], caption: str) -> list[str]:
    w = lay.w
    x, y = lay.cell_box(cell)
    box = f'x="{x}" y="{y}" width="{SIDE}" height="{SIDE}" rx="2"'
    out = []
    if cell in w.rack_cells:
        stroke = items.get(cell)
        extra = f' stroke="{stroke}" stroke-width="5"' if stroke else f' stroke="{OUTLINE}"'
        out.append(f'<rect {box} fill="{RACK}"{extra}/>')
    elif cell in w.blocked:
        out.append(f'<rect {box} fill="url(#hatch)" stroke="{OUTLINE}"/>')
    else:
        out.append(f'<rect {box} fill="white"/>')
        share = SIDE / max(len(users), 1)
        for k, colour in enumerate(users):
            out.append(
                f'<rect x="{x + k * share:.1f}" y="{y}" width="{share:.1f}" height="{SIDE}" fill="{tint(colour)}"/>'
            )
        out.append(f'<rect {box} fill="none" stroke="{OUTLINE}"/>')
    fg = "white" if cell in w.rack_cells else "#222"
    out.append(f'<text x="{x + 5}" y="{y + 16}" font-size="14" fill="{fg}">{caption}</text>')
    return out


def _grid(lay: ReplayGeometry, robots: Sequence[RobotModel]) -> list[str]:
    w = lay.w
    users = path_colours(robots)
    items = item_colours(robots)
    arrows = lane_arrows(w)
    out = [
        '<defs><pattern id="hatch" width="8" height="8" patternUnits="userSpaceOnUse">'
        f'<rect width="8" height="8" fill="{BLOCKED}"/>'
        '<path d="M0,8 L8,0" stroke="#666" stroke-width="1.2"/></pattern></defs>',
        '<rect width="100%" height="100%" fill="white"/>',
    ]
    for cell in range(1, w.rows * w.cols + 1):
        out += _cell_rect(lay, cell, users.get(cell, []), items, numbered(cell, arrows))
    for y, cell, text in ((MARGIN, w.waiting, "waiting area"), (lay.delivery_y, w.delivery_cell, "delivery")):
        out.append(
            f'<rect x="{MARGIN}" y="{y}" width="{lay.grid_w}" height="{BAND_H}" fill="{BAND}" stroke="{OUTLINE}"/>'
        )
        out.append(f'<text x="{MARGIN + 12}" y="{y + BAND_H / 2 + 6}" font-size="16">{cell} – {text}</text>')
    return out


def legend_lines(robots: Sequence[RobotModel]) -> list[tuple[RobotModel, list[str]]]:
    """Each robot with its tasks, a line each: ``1 → 18 → 41``."""
    return [(rm, [" → ".join(str(cell) for _, cell in t.stops) for t in rm.tasks] or [""]) for rm in robots]


def _legend(lay: ReplayGeometry) -> list[str]:
    x = lay.legend_x
    out = []
    extra = 0
    for k, (rm, lines) in enumerate(lay.legend):
        y = lay.legend_y(k, extra)
        out.append(f'<rect x="{x}" y="{y}" width="66" height="20" fill="{colour_of_robot(rm.robot)}"/>')
        out.append(
            f'<text x="{x + 6}" y="{y + 15}" font-size="13" font-weight="bold" fill="white">robot {rm.robot}</text>'
        )
        for n, text in enumerate(lines):
            out.append(
                f'<text x="{x + LEGEND_TEXT}" y="{y + 15 + n * LEGEND_LINE}" '
                f'font-size="{LEGEND_SIZE}">{html.escape(text)}</text>'
            )
        extra += len(lines) - 1
    y = lay.legend_y(len(lay.legend), extra) + 14
    out.append(
        f'<path d="M{x},{y} h22" stroke="{DISABLED}" stroke-width="3"/>'
        f'<rect x="{x + 22}" y="{y - 9}" width="6" height="18" rx="2" fill="{DISABLED}"/>'
    )
    out.append(f'<text x="{x + 36}" y="{y + 5}" font-size="12">move disabled</text>')
    return out


def _only_at(i: int, frames: int, total: float) -> str:
    """A looping animation that shows its parent during frame ``i`` only."""
    a, b = i / frames, (i + 1) / frames
    if frames == 1:
        return ""
    if i == 0:
        values, times = "visible;hidden", f"0;{b:.6f}"
    elif i + 1 == frames:
        values, times = "hidden;visible", f"0;{a:.6f}"
    else:
        values, times = "hidden;visible;hidden", f"0;{a:.6f};{b:.6f}"
    return (
        f'<animate attributeName="visibility" values="{values}" keyTimes="{times}" '
        f'dur="{total:.2f}s" calcMode="discrete" repeatCount="indefinite"/>'
    )


def _edge_points(
    lay: ReplayGeometry, a: int, b: int
) -> tuple[tuple[float, float], tuple[float, float], tuple[int, int]] | None:
    """The facing edges of a move from cell ``a`` to ``b``: (start, bar centre, direction)."""
    w = lay.w
    if lay.in_grid(a) and lay.in_grid(b):
        (ax, ay), (bx, by) = lay.centre(a), lay.centre(b)
        dx, dy = (bx > ax) - (bx < ax), (by > ay) - (by < ay)
        start = (ax + dx * SIDE / 2, ay + dy * SIDE / 2)
    elif a == w.waiting and lay.in_grid(b):
        bx, _ = lay.centre(b)
        dx, dy, start = 0, 1, (bx, MARGIN + BAND_H)
    elif b == w.delivery_cell and lay.in_grid(a):
        ax, ay = lay.centre(a)
        dx, dy, start = 0, 1, (ax, ay + SIDE / 2)
    else:
        return None
    return start, (start[0] + dx * GAP * 0.7, start[1] + dy * GAP * 0.7), (dx, dy)


def _disabled_mark(lay: ReplayGeometry, rid: int, label: int, a: int, b: int) -> str:
    points = _edge_points(lay, a, b)
    if points is None:
        return ""
    (sx, sy), (bx, by), (dx, dy) = points
    hx, hy = (7, 26) if dx else (26, 7)
    return (
        f"<g><title>robot {rid}: {label} ({a} → {b}) disabled</title>"
        f'<path d="M{sx:.1f},{sy:.1f} L{bx - dx * 3:.1f},{by - dy * 3:.1f}" stroke="{colour_of_robot(rid)}" '
        f'stroke-width="3.5"/><rect x="{bx - hx / 2:.1f}" y="{by - hy / 2:.1f}" width="{hx}" '
        f'height="{hy}" rx="2" fill="{DISABLED}" stroke="white" stroke-width="1"/></g>'
    )


def _caption(lay: ReplayGeometry, i: int, f: Frame) -> str:
    y = lay.delivery_y + BAND_H + 26
    return f'<text x="{MARGIN}" y="{y}" font-size="{CAPTION_SIZE}">{html.escape(f.caption(i))}</text>'


def _frames(lay: ReplayGeometry, frames: Sequence[Frame], total: float) -> list[str]:
    """Per frame: the disabled moves and the caption, shown during that frame only."""
    out = []
    for i, f in enumerate(frames):
        marks = "".join(_disabled_mark(lay, *d) for d in f.disabled)
        hidden = ' visibility="hidden"' if i else ""
        out.append(f'<g class="frame"{hidden}>{marks}{_caption(lay, i, f)}{_only_at(i, len(frames), total)}</g>')
    return out


def _discs(lay: ReplayGeometry, frames: Sequence[Frame], total: float) -> list[str]:
    out = []
    n = len(frames)
    times = ";".join(f"{i / n:.6f}" for i in range(n)) + ";1"
    splines = ";".join([SPLINE] * n)
    for rid in lay.ids:
        spots, seen = [], []
        for f in frames:
            cell = f.cell_of(rid)
            seen.append(cell is not None)
            spots.append(lay.disc(cell, rid) if cell is not None else None)
        first = next(p for p in spots if p is not None)
        filled = []
        for p in spots:
            first = p or first
            filled.append(first)
        filled.append(filled[-1])  # the last frame rests until the loop restarts
        values = ";".join(f"{x:.1f},{y:.1f}" for x, y in filled)
        move = (
            (
                f'<animateTransform attributeName="transform" type="translate" values="{values}" '
                f'keyTimes="{times}" calcMode="spline" keySplines="{splines}" dur="{total:.2f}s" '
                f'repeatCount="indefinite"/>'
            )
            if n > 1
            else ""
        )
        show = ""
        if not all(seen):
            vis = ";".join("visible" if s else "hidden" for s in seen)
            show = (
                f'<animate attributeName="visibility" values="{vis}" '
                f'keyTimes="{";".join(f"{i / n:.6f}" for i in range(n))}" dur="{total:.2f}s" '
                f'calcMode="discrete" repeatCount="indefinite"/>'
            )
        x0, y0 = filled[0]
        out.append(
            f'<g class="robot" data-robot="{rid}" transform="translate({x0:.1f},{y0:.1f})">'
            f"<title>robot {rid}</title>{move}{show}"
            f'<circle r="{lay.radius:.1f}" fill="{colour_of_robot(rid)}" stroke="#222" '
            f'stroke-width="1.5"/><text text-anchor="middle" y="5" font-size="14" '
            f'font-weight="bold" fill="white">{rid}</text></g>'
        )
    return out


def outcome_line(trace: Trace) -> str:
    """The run's outcome in a few words, under the picture."""
    return f"{trace.end.outcome}: {trace.events_fired} events, largest SUP(q) {trace.max_supervisor_states}"


def replay_svg(model: Model, robots: Sequence[RobotModel], trace: Trace) -> str:
    """The animated SVG of a run."""
    if model.warehouse is None:
        raise ValueError("the spec has no warehouse to replay on")
    frames = replay_frames(robots, trace)
    ids = sorted({r for f in frames for r in f.robots})
    lay = ReplayGeometry(model.warehouse, ids, legend_lines(robots), [f.caption(i) for i, f in enumerate(frames)])
    total = len(frames) * STEP_SECONDS
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{lay.width}" height="{lay.height}" '
        f'viewBox="0 0 {lay.width} {lay.height}" font-family="Helvetica, Arial, sans-serif" '
        f'data-step-seconds="{STEP_SECONDS}" data-frames="{len(frames)}">'
    ]
    parts += _grid(lay, robots)
    parts += _legend(lay)
    parts += _frames(lay, frames, total)
    parts += _discs(lay, frames, total)
    parts.append(
        f'<text x="{MARGIN}" y="{lay.delivery_y + BAND_H + 48}" font-size="13" '
        f'fill="#555">{html.escape(outcome_line(trace))}</text>'
    )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"
