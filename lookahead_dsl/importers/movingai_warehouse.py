"""A MovingAI map and scenario as a warehouse model, and as ``.des`` text.

Cells are numbered row by row from 1, as in the paper (cell = y * width +
x + 1, x the column and y the row from 0 at the top left); obstacles become
blocked cells; each scenario line becomes a robot with one task without an
item, from its start to its goal (its optimal length is not used).  As in
the paper, a robot enters its start from the waiting area and leaves its
goal for the delivery.

``crop`` keeps a rectangle of the map (both corners included) and the
agents whose start and goal lie in it and are still connected inside it;
``robots`` then takes the first N of them.  A warehouse holds at most
``semantics.grid.MAX_CELLS`` cells: a larger map must be cropped.

>>> from lookahead_dsl.importers.movingai import parse_map, parse_scenario
>>> grid = parse_map("type octile\\nheight 2\\nwidth 3\\nmap\\n..@\\n...\\n", "tiny.map")
>>> agents = parse_scenario("version 1\\n0\\ttiny.map\\t3\\t2\\t0\\t0\\t2\\t1\\t3\\n", "t.scen", grid)
>>> done = movingai_model(grid, agents)
>>> done.model.warehouse.blocked, done.model.robots[0].tasks[0].stops
(frozenset({3}), (('start', 1), ('goal', 6)))
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

from ..semantics.grid import MAX_CELLS as MAX_GRID_CELLS
from ..semantics.model import Lane, Lookahead, Model, Mutex, Robot, Task, Warehouse
from .lanes import corridor_lanes
from .movingai import Agent, GridMap

# The lookahead line an imported spec ends with.
# ``guard plan`` (online/plan.py): on warehouse-10-20-10-2-1 with ``--lanes``
# the first 500 and 1,000 agents of random-1 deliver in 198 and 211 ticks
# (docs/online.md, the plan guard).
IMPORT_LOOKAHEAD = Lookahead(
    3, "optimistic", "local", choice="progress", guard="plan", written=("attitude", "choice", "guard", "reading")
)
# With another guard, an imported fleet gets ``admit K`` (online/admit.py)
# with K one robot per ADMIT_CELLS free cells but at least ADMIT_LEAST, when
# it has more robots than K.  On warehouse-10-20-10-2-1 (5,699 free cells, so
# admit 142) 1,000 robots with ``guard rescue`` deliver in about 710 ticks; with
# no limit they jam (docs/online.md, admission).  ``guard plan`` takes no
# ``admit`` (E407): the plan says when each robot enters.
ADMIT_CELLS = 40
ADMIT_LEAST = 100
_WIDTH = 96  # wrap blocked-cell lines after this many characters


class ImportOptionError(ValueError):
    """An option that does not fit the files (a crop off the map, more robots
    than there are agents)."""


@dataclass(frozen=True)
class Crop:
    """A rectangle of the map, both corners included."""

    x0: int
    y0: int
    x1: int
    y1: int

    @property
    def width(self) -> int:
        return self.x1 - self.x0 + 1

    @property
    def height(self) -> int:
        return self.y1 - self.y0 + 1

    def holds(self, point: tuple[int, int]) -> bool:
        x, y = point
        return self.x0 <= x <= self.x1 and self.y0 <= y <= self.y1

    def cell(self, point: tuple[int, int]) -> int:
        """The cell number of a map point inside the rectangle."""
        return (point[1] - self.y0) * self.width + point[0] - self.x0 + 1


@dataclass(frozen=True)
class Imported:
    """A model made from a map and a scenario, and what it was made from.

    ``agents[k - 1]`` is robot k's scenario line; ``total`` the scenario's
    agents; ``outside`` agents were left out because the crop does not hold
    their start or goal, ``cut_off`` because inside the crop their goal
    cannot be reached from their start; ``robots`` and ``cropped`` the
    options given.
    """

    model: Model
    grid: GridMap
    scenario: str
    crop: Crop
    agents: tuple[Agent, ...]
    total: int
    outside: int = 0
    cut_off: int = 0
    robots: int | None = None
    cropped: bool = False
    lanes: bool = False

    @property
    def options(self) -> str:
        """The options as the command line takes them."""
        words = [f"--robots {self.robots}"] if self.robots is not None else []
        if self.cropped:
            c = self.crop
            words.append(f"--crop {c.x0},{c.y0},{c.x1},{c.y1}")
        if self.lanes:
            words.append("--lanes")
        return " ".join(words)


def movingai_model(
    grid: GridMap,
    agents: list[Agent],
    robots: int | None = None,
    crop: Crop | None = None,
    scenario: str = "",
    file: str | None = None,
    lookahead: Lookahead = IMPORT_LOOKAHEAD,
    lanes: bool = False,
) -> Imported:
    """The warehouse model of ``grid`` with ``agents`` as robots (see the
    module docstring; ``scenario`` names their file); ``lanes``: every
    corridor one cell wide is a one-way lane (:mod:`.lanes`).
    :class:`ImportOptionError` when ``crop`` leaves the map, ``robots`` is
    more than the agents kept, or the lanes cut an agent's goal off."""
    area = crop if crop is not None else Crop(0, 0, grid.width - 1, grid.height - 1)
    _check_crop(area, grid)
    inside = [a for a in agents if area.holds(a.start) and area.holds(a.goal)]
    region = _regions(grid, area)
    kept = [a for a in inside if region[area.cell(a.start)] == region[area.cell(a.goal)]]
    if robots is not None and robots > len(kept):
        where = " inside the crop" if crop is not None else ""
        raise ImportOptionError(f"--robots {robots}: the scenario has {len(kept)} agents{where}")
    chosen = kept[:robots] if robots is not None else kept
    warehouse = Warehouse(area.height, area.width, blocked=frozenset(_obstacles(grid, area)))
    if lanes:
        warehouse = replace(warehouse, lanes=_lanes(grid, area))
        _check_lanes(warehouse, area, chosen)
    fleet = tuple(Robot(k, (Task(area.cell(a.start), None, area.cell(a.goal)),)) for k, a in enumerate(chosen, start=1))
    admit = fleet_admit(warehouse, len(fleet)) if lookahead.admit is None and lookahead.guard != "plan" else None
    if admit is not None:
        lookahead = replace(lookahead, admit=admit, written=tuple(sorted({*lookahead.written, "admit"})))
    name = file if file is not None else os.path.splitext(os.path.basename(grid.file))[0] + ".des"
    model = Model(name, warehouse=warehouse, robots=fleet, mutex=(Mutex(),), lookahead=lookahead)
    return Imported(
        model,
        grid,
        scenario,
        area,
        tuple(chosen),
        len(agents),
        len(agents) - len(inside),
        len(inside) - len(kept),
        robots,
        crop is not None,
        lanes,
    )


def fleet_admit(warehouse: Warehouse, robots: int) -> int | None:
    """The ``admit K`` an imported spec gets: one robot per ``ADMIT_CELLS``
    free cells but at least ``ADMIT_LEAST``, when there are more robots than
    that (None otherwise)."""
    k = max(ADMIT_LEAST, len(warehouse.free_cells()) // ADMIT_CELLS)
    return k if robots > k else None


def _lanes(grid: GridMap, area: Crop) -> tuple[Lane, ...]:
    found = corridor_lanes(grid.is_free, area.x0, area.y0, area.x1, area.y1)
    return tuple(Lane(d, frozenset(area.cell(p) for p in cells)) for d, cells in found)


def _check_lanes(warehouse: Warehouse, area: Crop, agents: list[Agent]) -> None:
    """Every agent's goal still reached from its start along the lanes: the
    cells that reach the first agent's start and that it reaches are one
    strongly connected part (two searches); an agent outside it gets a
    search of its own."""
    if not agents:
        return
    first = area.cell(agents[0].start)
    strong = warehouse.reachable(first) & warehouse.reachable(first, backward=True)
    for a in agents:
        s, g = area.cell(a.start), area.cell(a.goal)
        if not (s in strong and g in strong) and g not in warehouse.reachable(s):
            raise ImportOptionError(
                f"--lanes: the one-way corridors cut the goal {a.goal} of scenario line {a.line} "
                f"off from its start {a.start}: import without --lanes, or leave the agent out with --robots or --crop"
            )


def _check_crop(area: Crop, grid: GridMap) -> None:
    if not (0 <= area.x0 <= area.x1 < grid.width and 0 <= area.y0 <= area.y1 < grid.height):
        raise ImportOptionError(
            f"--crop {area.x0},{area.y0},{area.x1},{area.y1} is not a rectangle of the map "
            f"(x 0..{grid.width - 1}, y 0..{grid.height - 1}, X0 <= X1, Y0 <= Y1)"
        )
    if area.width * area.height > MAX_GRID_CELLS:
        raise ImportOptionError(
            f"{area.width} x {area.height} = {area.width * area.height:,} cells are more than the "
            f"{MAX_GRID_CELLS:,} a warehouse may have: --crop X0,Y0,X1,Y1 a part of the map"
        )


def _obstacles(grid: GridMap, area: Crop) -> list[int]:
    return [
        area.cell((x, y))
        for y in range(area.y0, area.y1 + 1)
        for x in range(area.x0, area.x1 + 1)
        if not grid.is_free(x, y)
    ]


def _regions(grid: GridMap, area: Crop) -> list[int]:
    """For each cell of the rectangle, the number of its connected free
    region (0 for an obstacle); one flood fill for all agents."""
    size = area.width * area.height
    region = [0] * (size + 1)
    count = 0
    for y in range(area.y0, area.y1 + 1):
        for x in range(area.x0, area.x1 + 1):
            if grid.is_free(x, y) and not region[area.cell((x, y))]:
                count += 1
                _flood(grid, area, (x, y), count, region)
    return region


def _flood(grid: GridMap, area: Crop, seed: tuple[int, int], mark: int, region: list[int]) -> None:
    region[area.cell(seed)] = mark
    todo = [seed]
    while todo:
        x, y = todo.pop()
        for point in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if area.holds(point) and grid.is_free(*point) and not region[area.cell(point)]:
                region[area.cell(point)] = mark
                todo.append(point)


def movingai_spec(done: Imported) -> str:
    """The ``.des`` text of an import: a comment header naming the source
    files and the options, the warehouse with its blocked cells as ranges, one
    robot per agent kept, the mutex rule and the lookahead line."""
    model, grid, area = done.model, done.grid, done.crop
    lines = _header(done)
    lines += ["warehouse {", f"  grid {area.height} x {area.width}"]
    rows = [(y, _blocked_row(grid, area, y)) for y in range(area.y0, area.y1 + 1)]
    lines += _commented([(row, f"y {y}") for y, row in rows if row])
    assert model.warehouse is not None, "an import always has a warehouse"
    lines += _commented([_lane_lines(lane, area) for lane in model.warehouse.lanes if lane.cells])
    lines.append("}")
    robots = []
    for robot, agent in zip(model.robots, done.agents):
        task = robot.tasks[0]
        (sx, sy), (gx, gy) = agent.start, agent.goal
        robots.append(
            (
                [f"robot {robot.id} {{ start {task.start}  goal {task.goal} }}"],
                f"line {agent.line}: ({sx}, {sy}) -> ({gx}, {gy})",
            )
        )
    lines += _commented(robots)
    lines.append("mutex cells except waiting delivery")
    if model.lookahead.admit is not None:
        lines.append(
            f"# admit {model.lookahead.admit}: at most {model.lookahead.admit} robots on the grid at once,"
            f" one per {ADMIT_CELLS} free cells (at least {ADMIT_LEAST})"
        )
    lines.append(lookahead_line(model.lookahead))
    return "\n".join(lines) + "\n"


def _commented(blocks: list[tuple[list[str], str]]) -> list[str]:
    """Each block's lines, its comment after the first, the comments aligned."""
    column = max((len(lines[0]) for lines, _ in blocks), default=0)
    out = []
    for lines, comment in blocks:
        out.append(lines[0].ljust(column) + f"  # {comment}")
        out += lines[1:]
    return out


def _header(done: Imported) -> list[str]:
    grid, area = done.grid, done.crop
    scen = os.path.basename(done.scenario) if done.scenario else "(not named)"
    options = f" {done.options}" if done.options else ""
    lines = [
        f"# Imported by `lookahead import movingai MAP SCEN{options}` from",
        f"#   map       {os.path.basename(grid.file)} ({grid.width} x {grid.height}, {grid.free_count:,} free cells)",
        f"#   scenario  {scen} ({done.total:,} agents),",
        "# public MAPF benchmark data of the MovingAI collection (Sturtevant 2012).",
    ]
    if done.cropped:
        lines.append(
            f"# Kept: the rectangle x {area.x0}..{area.x1}, y {area.y0}..{area.y1} "
            f"({done.outside:,} agents outside it, {done.cut_off:,} cut off inside it)."
        )
    cell = f"(y - {area.y0}) * {area.width} + (x - {area.x0}) + 1" if done.cropped else f"y * {area.width} + x + 1"
    lines += [
        f"# Cell = {cell}, x the column and y the row from 0 at the top left;",
        f"# obstacles are blocked cells.  Robot k is the k-th agent kept ({len(done.agents):,} robots),",
        "# a task without an item from its start to its goal (the optimal length is not used);",
        "# as in the paper it enters its start from the waiting area and leaves its goal for",
        "# the delivery.",
    ]
    return lines


def _blocked_row(grid: GridMap, area: Crop, y: int) -> list[str]:
    """``blocked`` lines for map row ``y``."""
    return _cell_lines("blocked", [area.cell((x, y)) for x in range(area.x0, area.x1 + 1) if not grid.is_free(x, y)])


def _lane_lines(lane: Lane, area: Crop) -> tuple[list[str], str]:
    """``oneway`` lines for a lane, and the row or column it lies on."""
    first = min(lane.cells)
    y, x = divmod(first - 1, area.width)
    where = f"y {y + area.y0}" if lane.direction in ("east", "west") else f"x {x + area.x0}"
    return _cell_lines(f"oneway {lane.direction}", sorted(lane.cells)), where


def _cell_lines(keyword: str, cells: list[int]) -> list[str]:
    """``keyword CELLS`` lines: runs of consecutive cells as ranges, wrapped
    after about ``_WIDTH`` characters (continuation lines under the first cell)."""
    runs: list[str] = []
    k = 0
    while k < len(cells):
        end = k
        while end + 1 < len(cells) and cells[end + 1] == cells[end] + 1:
            end += 1
        a, b = cells[k], cells[end]
        runs.append(f"{a}" if a == b else f"{a}..{b}")
        k = end + 1
    if not runs:
        return []
    head = f"  {keyword}"
    out, line = [], head
    for run in runs:
        if len(line) + 1 + len(run) > _WIDTH and line != head:
            out.append(line)
            line = " " * len(head)
        line += " " + run
    out.append(line)
    return out


def lookahead_line(lookahead: Lookahead) -> str:
    """The ``lookahead`` line that reads back as ``lookahead`` (the options
    that differ from the defaults, attitude and reading always)."""
    words = [f"lookahead {lookahead.n}", lookahead.attitude, lookahead.reading]
    if lookahead.path == "slack":
        words.append(f"slack {lookahead.slack}")
    if lookahead.choice != "smallest":
        words.append(f"choice {lookahead.choice}")
    if lookahead.choice == "random":
        words.append(f"seed {lookahead.seed}")
    if lookahead.decompose:
        words.append("decompose")
    if lookahead.grow:
        words.append(f"grow {lookahead.grow}")
    if lookahead.guard != "off":
        words.append(f"guard {lookahead.guard}")
    if lookahead.admit is not None:
        words.append(f"admit {lookahead.admit}")
    return " ".join(words)
