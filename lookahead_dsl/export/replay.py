"""A run replayed over the warehouse grid: a self-contained animated SVG or HTML page.

The picture draws the grid (racks dark, blocked cells hatched grey), each
robot as a coloured disc that jumps from cell to cell at every event
(SMIL ``<animate>``, no script), and, at each step, the moves the robot's
model offers there that the supervisor disabled, as short red bars on the
side of the cell they would leave by.  The HTML page wraps the same SVG with
a legend and the step list.  Nothing depends on time or paths, so the output
is deterministic.
"""

from __future__ import annotations

import html
import json
from typing import Any, Sequence

from ..semantics.model import MOVES, Model, Warehouse

CELL = 40
PAD = 30
STEP_SECONDS = 0.6
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
           "#17becf", "#bcbd22", "#7f7f7f")


def _warehouse(model: Model) -> Warehouse:
    if model.warehouse is None:
        raise ValueError("the spec has no warehouse to replay on")
    return model.warehouse


def _centre(model: Model, cell: int, robot_index: int) -> tuple[float, float]:
    w = _warehouse(model)
    if cell == w.waiting:
        return PAD + (robot_index + 0.5) * CELL * 0.6, PAD * 0.5
    if cell == w.delivery_cell:
        return PAD + (robot_index + 0.5) * CELL * 0.6, PAD * 1.5 + w.rows * CELL
    r, c = w.coords(cell)
    return PAD + (c + 0.5) * CELL, PAD + (r + 0.5) * CELL


def _grid(model: Model) -> list[str]:
    w = _warehouse(model)
    out = []
    racks, blocked = w.rack_cells, w.blocked
    for cell in range(1, w.rows * w.cols + 1):
        r, c = w.coords(cell)
        fill = "#333" if cell in racks else ("#bbb" if cell in blocked else "#fff")
        x, y = PAD + c * CELL, PAD + r * CELL
        out.append(f'<rect x="{x}" y="{y}" width="{CELL}" height="{CELL}" fill="{fill}" stroke="#999"/>')
        colour = "#eee" if cell in racks else "#999"
        out.append(f'<text x="{x + 3}" y="{y + 11}" font-size="9" fill="{colour}">{cell}</text>')
    out.append(f'<text x="{PAD}" y="{PAD * 0.5 - 8}" font-size="10">waiting {w.waiting}</text>')
    out.append(f'<text x="{PAD}" y="{PAD * 1.5 + w.rows * CELL + 18}" font-size="10">'
               f'delivery {w.delivery_cell}</text>')
    return out


def _offered(robots: Sequence[Any], rid: int, cell: int) -> dict[int, str]:
    """label -> direction of every move robot ``rid``'s model has out of ``cell``."""
    for rm in robots:
        if rm.robot == rid:
            out = {}
            for s, c in enumerate(rm.cells):
                if c == cell:
                    for lab in rm.automaton.delta[s]:
                        out[lab] = rm.direction.get(lab, "")
            return out
    return {}


def _disabled_marks(model, robots, steps, total) -> list[str]:
    out = []
    for i, step in enumerate(steps):
        marks = []
        enabled = set(step["enabled"])
        w = _warehouse(model)
        for k, (rid, cell) in enumerate(zip(step["robots"], step["state"])):
            if cell in (w.waiting, w.delivery_cell):
                continue
            x, y = _centre(model, cell, k)
            for lab, direction in sorted(_offered(robots, rid, cell).items()):
                if lab in enabled or direction not in MOVES:
                    continue
                dr, dc = MOVES[direction]
                bx, by = x + dc * CELL * 0.42, y + dr * CELL * 0.42
                hx, hy = (CELL * 0.3, 3) if dr else (3, CELL * 0.3)
                marks.append(f'<rect x="{bx - hx / 2:.1f}" y="{by - hy / 2:.1f}" width="{hx:.1f}" '
                             f'height="{hy:.1f}" fill="#e00"><title>{lab} disabled</title></rect>')
        if marks:
            out.append(f'<g visibility="hidden">{"".join(marks)}{_only_at(i, len(steps), total)}</g>')
    return out


def _only_at(i: int, frames: int, total: float) -> str:
    """A looping animation that shows its parent during frame ``i`` only."""
    a, b = i / frames, (i + 1) / frames
    if i == 0:
        values, times = "visible;hidden", f"0;{b:.6f}"
    elif i + 1 == frames:
        values, times = "hidden;visible", f"0;{a:.6f}"
    else:
        values, times = "hidden;visible;hidden", f"0;{a:.6f};{b:.6f}"
    return (f'<animate attributeName="visibility" values="{values}" keyTimes="{times}" '
            f'dur="{total:.2f}s" calcMode="discrete" repeatCount="indefinite"/>')


def _robots(model, steps, total) -> list[str]:
    ids: list[int] = sorted({r for s in steps for r in s["robots"]})
    out = []
    for k, rid in enumerate(ids):
        xs, ys = [], []
        for s in steps:
            if rid in s["robots"]:
                j = s["robots"].index(rid)
                x, y = _centre(model, s["state"][j], j)
            else:
                x, y = -CELL, -CELL
            xs.append(f"{x:.1f}")
            ys.append(f"{y:.1f}")
        colour = COLOURS[k % len(COLOURS)]
        anim = "".join(
            f'<animate attributeName="{a}" values="{";".join(v)}" dur="{total:.2f}s" '
            f'calcMode="discrete" repeatCount="indefinite"/>' for a, v in (("cx", xs), ("cy", ys)))
        out.append(f'<circle r="{CELL * 0.3}" cx="{xs[0]}" cy="{ys[0]}" fill="{colour}" stroke="#000">'
                   f'<title>robot {rid}</title>{anim}</circle>')
    return out


def replay_svg(model: Model, robots: Sequence[Any], trace: dict[str, Any]) -> str:
    """The animated SVG of a run (``trace``: the JSON of ``lookahead run``)."""
    w = _warehouse(model)
    steps = list(trace["steps"])
    final = {"state": trace["final_state"], "robots": trace["robots"], "enabled": [], "fired": None}
    frames = steps + [final]
    total = max(len(frames), 1) * STEP_SECONDS
    width = 2 * PAD + w.cols * CELL
    height = 3 * PAD + w.rows * CELL + 10
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
             f'viewBox="0 0 {width} {height}" font-family="sans-serif">']
    parts += _grid(model)
    parts += _disabled_marks(model, robots, frames, total)
    parts += _robots(model, frames, total)
    outcome = html.escape(f"{trace['outcome']}: {trace['events_fired']} events, "
                          f"largest SUP {trace['max_supervisor_states']}")
    parts.append(f'<text x="{PAD}" y="{height - 4}" font-size="11">{outcome}</text>')
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def replay_html(model: Model, robots: Sequence[Any], trace: dict[str, Any]) -> str:
    """A self-contained page: the animated SVG, a legend and the steps."""
    svg = replay_svg(model, robots, trace)
    rows = []
    for i, s in enumerate(trace["steps"]):
        rows.append(f"<tr><td>{i}</td><td>{html.escape(str(s['state']))}</td>"
                    f"<td>{s['supervisor_states']}</td><td>{html.escape(str(s['enabled']))}</td>"
                    f"<td>{'' if s['fired'] is None else s['fired']}</td></tr>")
    ids = sorted({r for s in trace["steps"] for r in s["robots"]} | set(trace["robots"]))
    legend = " ".join(f'<span style="color:{COLOURS[k % len(COLOURS)]}">&#9679; robot {r}</span>'
                      for k, r in enumerate(ids))
    return ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>lookahead replay</title>"
            "<style>body{font-family:sans-serif} td{padding:0 .6em}</style></head><body>\n"
            f"<h1>Replay of {html.escape(model.file.split('/')[-1])}</h1>\n<p>{legend}; red bars: "
            "moves the supervisor disabled at that step.</p>\n"
            f"{svg}<table><tr><th>step</th><th>cells</th><th>SUP(q)</th><th>enabled</th>"
            f"<th>fired</th></tr>\n" + "\n".join(rows) + "\n</table></body></html>\n")


def render_replay(model: Model, robots: Sequence[Any], trace: str | dict[str, Any], fmt: str) -> bytes:
    """The replay as bytes: ``fmt`` is "svg" or "html"."""
    data = json.loads(trace) if isinstance(trace, str) else trace
    if fmt == "svg":
        return replay_svg(model, robots, data).encode("utf-8")
    if fmt == "html":
        return replay_html(model, robots, data).encode("utf-8")
    raise ValueError(f"a replay is drawn as .svg or .html, not .{fmt}")
