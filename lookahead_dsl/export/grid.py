"""The warehouse as a picture (the paper's Figs. 3, 4 and 6), as DOT text.

Every cell is a box pinned at its grid position (render with ``neato -n2``):
its number, racks dark, blocked cells grey, the waiting area 0 above and the
delivery 71 below.  Each robot has its own colour: its path region is tinted
(a cell on several robots' paths is striped), its moves are drawn as thin
arrows, and badges mark its start ``S1``, item ``I1`` and goal ``G1``.  A
legend names the tasks.  The text is deterministic (sorted, no ids).
"""

from __future__ import annotations

from typing import Sequence

from ..semantics.model import Model
from ..warehouse.robots import RobotModel

# Points between cell centres, and a cell's side in inches.
PITCH = 72
SIDE = 0.72
PALETTE = (
    "#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd",
    "#17becf", "#e377c2", "#8c564b", "#bcbd22", "#7f7f7f",
    "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173",
    "#3182bd", "#e6550d", "#31a354", "#756bb1", "#636363",
)


def robot_colour(index: int) -> str:
    """The colour of the ``index``-th robot (0-based), cycling the palette."""
    return PALETTE[index % len(PALETTE)]


def tint(colour: str, amount: float = 0.3) -> str:
    """``colour`` mixed with white: ``amount`` of the colour is kept."""
    rgb = [int(colour[i : i + 2], 16) for i in (1, 3, 5)]
    return "#" + "".join(f"{round(255 - (255 - c) * amount):02x}" for c in rgb)


def grid_dot(model: Model, robots: Sequence[RobotModel]) -> str:
    """DOT text of the warehouse of ``model`` with ``robots``' tasks and paths."""
    w = model.warehouse
    if w is None:
        raise ValueError("the model has no warehouse")
    lines = [
        "digraph warehouse {",
        '  graph [bgcolor="white", pad="0.3", splines="line", outputorder="edgesfirst"];',
        '  node [shape="box", style="filled", fixedsize="true", fontname="Helvetica", '
        f'width="{SIDE}", height="{SIDE}", penwidth="1", color="#555555"];',
        '  edge [arrowsize="0.6", penwidth="2.5"];',
    ]
    regions = _regions(robots)
    badges = _badges(robots)
    items = {rm.tasks[i].item: k for k, rm in enumerate(robots) for i in range(len(rm.tasks))}
    for cell in range(1, w.rows * w.cols + 1):
        lines.append(_cell_node(model, cell, regions.get(cell, []), badges.get(cell, []), items))
    lines += _areas(model, robots)
    lines += _path_edges(model, robots)
    if robots:
        lines.append(_legend(model, robots))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _pos(model: Model, row: float, col: float) -> str:
    """A pinned position: row 0 at the top, in points."""
    w = model.warehouse
    return f'"{col * PITCH:.1f},{(w.rows - row) * PITCH:.1f}!"'


def _regions(robots: Sequence[RobotModel]) -> dict[int, list[int]]:
    """cell -> indices of the robots whose paths use it."""
    out: dict[int, list[int]] = {}
    for k, rm in enumerate(robots):
        for cell in sorted(set(rm.cells)):
            out.setdefault(cell, []).append(k)
    return out


def _badges(robots: Sequence[RobotModel]) -> dict[int, list[tuple[str, int]]]:
    """cell -> (text, robot index) badges: S<k> start, I<k> item, G<k> goal."""
    out: dict[int, list[tuple[str, int]]] = {}
    for k, rm in enumerate(robots):
        for n, task in enumerate(rm.tasks):
            suffix = f"{rm.robot}" if len(rm.tasks) == 1 else f"{rm.robot}.{n + 1}"
            for tag, cell in (("S", task.start), ("I", task.item), ("G", task.goal)):
                out.setdefault(cell, []).append((tag + suffix, k))
    return out


def _cell_node(model, cell, users, badges, items) -> str:
    w = model.warehouse
    row, col = w.coords(cell)
    attrs = {"pos": _pos(model, row, col), "tooltip": f'"cell {cell}"'}
    if cell in w.rack_cells:
        attrs["fillcolor"] = '"#2b2b2b"'
        owner = items.get(cell)
        if owner is not None:
            attrs["color"] = f'"{robot_colour(owner)}"'
            attrs["penwidth"] = '"5"'
        fg = "white"
    elif cell in w.blocked:
        attrs["fillcolor"] = '"#b0b0b0"'
        attrs["style"] = '"filled,diagonals"'
        fg = "#333333"
    else:
        fg = "black"
        others = [k for k in users]
        if len(others) == 1:
            attrs["fillcolor"] = f'"{tint(robot_colour(others[0]))}"'
        elif others:
            share = int(1000 / len(others)) / 1000  # Graphviz wants a sum <= 1
            attrs["style"] = '"striped"'
            attrs["fillcolor"] = '"' + ":".join(
                f"{tint(robot_colour(k))};{share:.3f}" for k in others
            ) + '"'
        else:
            attrs["fillcolor"] = '"white"'
    attrs["label"] = _cell_label(cell, badges, fg)
    body = ", ".join(f"{k}={v}" for k, v in attrs.items())
    return f"  c{cell} [{body}];"


def _cell_label(cell: int, badges, fg: str) -> str:
    size = 10 if len(badges) == 1 else 8
    cells = [
        f'<TD BGCOLOR="{robot_colour(k)}"><FONT COLOR="white" POINT-SIZE="{size}"><B>{text}</B></FONT></TD>'
        for text, k in badges
    ]
    rows = "".join("<TR>" + "".join(cells[i : i + 2]) + "</TR>" for i in range(0, len(cells), 2))
    second = f"<TR><TD><TABLE BORDER=\"0\" CELLSPACING=\"1\" CELLPADDING=\"1\">{rows}</TABLE></TD></TR>"
    return (
        '<<TABLE BORDER="0" CELLBORDER="0" CELLSPACING="0" CELLPADDING="0">'
        f'<TR><TD><FONT COLOR="{fg}" POINT-SIZE="14">{cell}</FONT></TD></TR>'
        f"{second if badges else ''}</TABLE>>"
    )


def _areas(model: Model, robots: Sequence[RobotModel]) -> list[str]:
    """The waiting area above the grid and the delivery below, with the
    robots' moves into and out of the grid."""
    w = model.warehouse
    width = w.cols * SIDE + (w.cols - 1) * (PITCH / 72 - SIDE)
    mid = (w.cols - 1) / 2
    out = []
    for name, cell, row, text in (
        ("waiting", w.waiting, -1.2, "waiting area"),
        ("delivery", w.delivery_cell, w.rows + 0.2, "delivery"),
    ):
        out.append(
            f'  {name} [pos={_pos(model, row, mid)}, width="{width:.2f}", height="0.6", '
            f'fillcolor="#eeeeee", label="{cell} – {text}", fontsize="16"];'
        )
    for k, rm in enumerate(robots):
        colour = robot_colour(k)
        first, last = rm.tasks[0].start, rm.tasks[-1].goal
        out.append(f'  waiting -> c{first} [color="{colour}", style="dashed"];')
        out.append(f'  c{last} -> delivery [color="{colour}", style="dashed"];')
    return out


def _path_edges(model: Model, robots: Sequence[RobotModel]) -> list[str]:
    """One arrow per cell pair a robot moves along (several robots: parallel
    lines in their colours)."""
    grid = set(range(1, model.warehouse.rows * model.warehouse.cols + 1))
    users: dict[tuple[int, int], list[int]] = {}
    for k, rm in enumerate(robots):
        pairs = {
            (rm.cells[a], rm.cells[b])
            for a, _, b in rm.automaton.transitions()
            if rm.cells[a] in grid and rm.cells[b] in grid
        }
        for pair in sorted(pairs):
            users.setdefault(pair, []).append(k)
    out = []
    for (a, b), ks in sorted(users.items()):
        colours = ":".join(robot_colour(k) for k in ks)
        out.append(f'  c{a} -> c{b} [color="{colours}"];')
    return out


def _legend(model: Model, robots: Sequence[RobotModel]) -> str:
    w = model.warehouse
    rows = "".join(
        f'<TR><TD BGCOLOR="{robot_colour(k)}"><FONT COLOR="white"><B>robot {rm.robot}</B></FONT></TD>'
        f'<TD ALIGN="LEFT">{_tasks_text(rm)}</TD></TR>'
        for k, rm in enumerate(robots)
    )
    label = (
        '<<TABLE BORDER="1" CELLBORDER="0" CELLSPACING="2" CELLPADDING="3">'
        f"{rows}</TABLE>>"
    )
    pos = _pos(model, (w.rows - 1) / 2, w.cols + 1.6)
    return f'  legend [shape="plain", style="", fixedsize="false", pos={pos}, label={label}];'


def _tasks_text(rm: RobotModel) -> str:
    return "; ".join(f"start {t.start}, item {t.item}, goal {t.goal}" for t in rm.tasks)
