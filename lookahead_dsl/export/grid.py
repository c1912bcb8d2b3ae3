"""The warehouse as a picture (the paper's Figs. 3, 4 and 6), as DOT text.

Every cell is a box pinned at its grid position (render with ``neato -n2``):
its number (and the arrow of a ``oneway`` lane that holds it), racks dark,
blocked cells grey, the waiting area 0 above and the delivery 71 below.  Robot n has its own colour (export/palette.py, shared
with the replay): its path region is tinted (a cell on several robots' paths
is striped), its moves are drawn as thin arrows, and badges mark its start ``S1``, item ``I1`` and goal ``G1``.  A
legend below the drawing names the tasks.  The text is deterministic (sorted, no ids).

A grid too large for cells of :data:`PITCH` points in a picture of
``MAX_WIDTH`` x ``MAX_HEIGHT`` (a MovingAI map of 161 x 63 cells) is drawn
as the overview of :mod:`.grid_overview` instead: small unnumbered cells,
path load, start and goal marks.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from ..semantics.model import Model, Warehouse
from ..warehouse.robots import RobotModel
from .grid_overview import MAX_HEIGHT, MAX_WIDTH, overview_dot
from .lanes import lane_arrows, numbered
from .palette import BAND, BLOCKED, RACK, colour_of_robot, robot_colour, tint

__all__ = ["PITCH", "grid_dot", "item_colours", "numbered_dot", "path_colours", "robot_colour", "tint"]

# Points between cell centres, and a cell's side in inches.
PITCH = 72
SIDE = 0.72


def grid_dot(model: Model, robots: Sequence[RobotModel]) -> str:
    """DOT text of the warehouse of ``model`` with ``robots``' tasks and paths
    (a grid too large for numbered cells of :data:`PITCH` points gets the
    overview of :mod:`.grid_overview`)."""
    w = model.warehouse
    if w is None:
        raise ValueError("the model has no warehouse")
    if w.cols * PITCH > MAX_WIDTH or w.rows * PITCH > MAX_HEIGHT:
        return overview_dot(model, robots)
    return numbered_dot(model, robots)


def numbered_dot(model: Model, robots: Sequence[RobotModel]) -> str:
    """The picture with numbered cells, badges and every robot's moves."""
    w = _warehouse(model)
    lines = [
        "digraph warehouse {",
        '  graph [bgcolor="white", pad="0.3", splines="line", outputorder="edgesfirst"];',
        '  node [shape="box", style="filled", fixedsize="true", fontname="Helvetica", '
        f'width="{SIDE}", height="{SIDE}", penwidth="1", color="#555555"];',
        '  edge [arrowsize="0.6", penwidth="2.5"];',
    ]
    regions = path_colours(robots)
    badges = _badges(robots)
    items = item_colours(robots)
    arrows = lane_arrows(w)
    for cell in range(1, w.rows * w.cols + 1):
        caption = numbered(cell, arrows)
        lines.append(_cell_node(model, cell, regions.get(cell, []), badges.get(cell, []), items, caption))
    lines += _areas(model, robots)
    lines += _path_edges(model, robots)
    if robots:
        lines.append(_legend(model, robots))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _warehouse(model: Model) -> Warehouse:
    """The model's warehouse: :func:`grid_dot` has checked there is one."""
    assert model.warehouse is not None, "grid_dot draws only models with a warehouse"
    return model.warehouse


def _pos(model: Model, row: float, col: float) -> str:
    """A pinned position: row 0 at the top, in points."""
    w = _warehouse(model)
    return f'"{col * PITCH:.1f},{(w.rows - row) * PITCH:.1f}!"'


def path_colours(robots: Sequence[RobotModel]) -> dict[int, list[str]]:
    """cell -> colours of the robots whose paths use it (robot order)."""
    out: dict[int, list[str]] = {}
    for rm in robots:
        for cell in sorted(set(rm.cells)):
            out.setdefault(cell, []).append(colour_of_robot(rm.robot))
    return out


def item_colours(robots: Sequence[RobotModel]) -> dict[int, str]:
    """rack -> colour of the robot that fetches its item."""
    return {t.item: colour_of_robot(rm.robot) for rm in robots for t in rm.tasks if t.item is not None}


def _badges(robots: Sequence[RobotModel]) -> dict[int, list[tuple[str, str]]]:
    """cell -> (text, colour) badges: S<k> start, I<k> item, G<k> goal."""
    out: dict[int, list[tuple[str, str]]] = {}
    for rm in robots:
        k = colour_of_robot(rm.robot)
        for n, task in enumerate(rm.tasks):
            suffix = f"{rm.robot}" if len(rm.tasks) == 1 else f"{rm.robot}.{n + 1}"
            for key, cell in task.stops:
                out.setdefault(cell, []).append((key[0].upper() + suffix, k))
    return out


def _cell_node(
    model: Model,
    cell: int,
    users: Sequence[str],
    badges: Sequence[tuple[str, str]],
    items: Mapping[int, str],
    caption: str,
) -> str:
    w = _warehouse(model)
    row, col = w.coords(cell)
    attrs = {"pos": _pos(model, row, col), "tooltip": f'"cell {cell}"'}
    if cell in w.rack_cells:
        attrs["fillcolor"] = f'"{RACK}"'
        owner = items.get(cell)
        if owner is not None:
            attrs["color"] = f'"{owner}"'
            attrs["penwidth"] = '"5"'
        fg = "white"
    elif cell in w.blocked:
        attrs["fillcolor"] = f'"{BLOCKED}"'
        attrs["style"] = '"filled,diagonals"'
        fg = "#333333"
    else:
        fg = "black"
        others = [k for k in users]
        if len(others) == 1:
            attrs["fillcolor"] = f'"{tint(others[0])}"'
        elif others:
            share = int(1000 / len(others)) / 1000  # Graphviz wants a sum <= 1
            attrs["style"] = '"striped"'
            attrs["fillcolor"] = '"' + ":".join(f"{tint(k)};{share:.3f}" for k in others) + '"'
        else:
            attrs["fillcolor"] = '"white"'
    attrs["label"] = _cell_label(caption, badges, fg)
    body = ", ".join(f"{k}={v}" for k, v in attrs.items())
    return f"  c{cell} [{body}];"


def _cell_label(caption: str, badges: Sequence[tuple[str, str]], fg: str) -> str:
    size = 10 if len(badges) == 1 else 8
    cells = [
        f'<TD BGCOLOR="{k}"><FONT COLOR="white" POINT-SIZE="{size}"><B>{text}</B></FONT></TD>' for text, k in badges
    ]
    rows = "".join("<TR>" + "".join(cells[i : i + 2]) + "</TR>" for i in range(0, len(cells), 2))
    second = f'<TR><TD><TABLE BORDER="0" CELLSPACING="1" CELLPADDING="1">{rows}</TABLE></TD></TR>'
    return (
        '<<TABLE BORDER="0" CELLBORDER="0" CELLSPACING="0" CELLPADDING="0">'
        f'<TR><TD><FONT COLOR="{fg}" POINT-SIZE="14">{caption}</FONT></TD></TR>'
        f"{second if badges else ''}</TABLE>>"
    )


def _areas(model: Model, robots: Sequence[RobotModel]) -> list[str]:
    """The waiting area above the grid and the delivery below, with the
    robots' moves into and out of the grid."""
    w = _warehouse(model)
    width = w.cols * SIDE + (w.cols - 1) * (PITCH / 72 - SIDE)
    mid = (w.cols - 1) / 2
    out = []
    for name, cell, row, text in (
        ("waiting", w.waiting, -1.2, "waiting area"),
        ("delivery", w.delivery_cell, w.rows + 0.2, "delivery"),
    ):
        out.append(
            f'  {name} [pos={_pos(model, row, mid)}, width="{width:.2f}", height="0.6", '
            f'fillcolor="{BAND}", label="{cell} – {text}", fontsize="16"];'
        )
    for rm in robots:
        colour = colour_of_robot(rm.robot)
        first, last = rm.tasks[0].start, rm.tasks[-1].goal
        out.append(f'  waiting -> c{first} [color="{colour}", style="dashed"];')
        out.append(f'  c{last} -> delivery [color="{colour}", style="dashed"];')
    return out


def _path_edges(model: Model, robots: Sequence[RobotModel]) -> list[str]:
    """One arrow per cell pair a robot moves along (several robots: parallel
    lines in their colours)."""
    w = _warehouse(model)
    grid = set(range(1, w.rows * w.cols + 1))
    users: dict[tuple[int, int], list[str]] = {}
    for rm in robots:
        pairs = {
            (rm.cells[a], rm.cells[b])
            for a, _, b in rm.automaton.transitions()
            if rm.cells[a] in grid and rm.cells[b] in grid
        }
        for pair in sorted(pairs):
            users.setdefault(pair, []).append(colour_of_robot(rm.robot))
    out = []
    for (a, b), ks in sorted(users.items()):
        colours = ":".join(ks)
        out.append(f'  c{a} -> c{b} [color="{colours}"];')
    return out


def _legend(model: Model, robots: Sequence[RobotModel]) -> str:
    """The legend as the graph's label: Graphviz places it below the drawing
    and makes room for it, so it never covers a cell however long the tasks."""
    rows = "".join(
        f'<TR><TD BGCOLOR="{colour_of_robot(rm.robot)}"><FONT COLOR="white"><B>robot {rm.robot}</B>'
        f'</FONT></TD><TD ALIGN="LEFT">{_tasks_text(rm)}</TD></TR>'
        for rm in robots
    )
    table = f'<TABLE BORDER="1" CELLBORDER="0" CELLSPACING="2" CELLPADDING="3">{rows}</TABLE>'
    label = f'<<TABLE BORDER="0" CELLSPACING="0" CELLPADDING="0"><TR><TD HEIGHT="14"></TD></TR><TR><TD>{table}</TD></TR></TABLE>>'
    return f'  graph [label={label}, labelloc="b", labeljust="l", fontname="Helvetica"];'


def _tasks_text(rm: RobotModel) -> str:
    return "; ".join(", ".join(f"{key} {cell}" for key, cell in t.stops) for t in rm.tasks)
