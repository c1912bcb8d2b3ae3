"""A synthetic but valid trace of a whole fleet, for the replay at fleet size.

The online supervisor does not yet run 1,000 robots in test time, so this
builds a trace another way: one at a time, in robot order, a robot enters
from the waiting area at its start, drives a shortest path to its goal over
the cells no robot is on (a BFS over the grid's free cells) and stays there.
A robot whose start is taken or that has no free path (the robots parked
before it wall it in) only enters at its start, if that is free, and stays
there (:func:`fleet_trace` says how many did not reach their goal).  At the
end every robot on the grid leaves for the delivery, in robot order.  One robot per cell holds by
construction and is checked again by :func:`cells_are_exclusive` from the
trace alone.  It is a schedule, not a supervised run: its moves are
shortest-path steps and its labels made up (robot * 10 the way in, + 1 a
move, + 2 the way out), not events of the robot models.
"""

from __future__ import annotations

from lookahead_dsl.online.trace import Header, Trace, TraceBuilder
from lookahead_dsl.semantics.model import Model
from lookahead_dsl.warehouse.grid import grid_graph


def fleet_trace(model: Model, snapshot_every: int = 1000, sink=None) -> tuple[Trace, int]:
    """(the trace, how many robots did not reach their goal)."""
    w = model.warehouse
    assert w is not None
    graph = grid_graph(w)
    ids = tuple(r.id for r in model.robots)
    build = TraceBuilder(
        Header(
            ids,
            (w.waiting,) * len(ids),
            (("schedule", "one robot at a time along a free shortest path"),),
            "",
            snapshot_every,
        ),
        sink=sink,
    )
    task = {r.id: (r.tasks[0].start, r.tasks[0].goal) for r in model.robots}
    held: dict[int, int] = {}  # cell -> the robot on it
    short = [r for r in ids if not _drive(build, graph, held, r, *task[r])]
    for r in short:  # into the grid at least, when its start is free
        if task[r][0] not in held:
            build.event(r * 10, r, task[r][0], seconds=0.0, sizes=(1,))
            held[task[r][0]] = r
    for r in sorted(held.values()):
        build.event(r * 10 + 2, r, w.delivery_cell, seconds=0.0, sizes=(1,))
    return build.end("delivered" if not short else "stopped"), len(short)


def _drive(build: TraceBuilder, graph, held: dict[int, int], r: int, start: int, goal: int) -> bool:
    """Robot ``r`` in at ``start`` and on to ``goal`` over cells no other robot holds, if it can."""
    path = _free_path(graph, held, r, start, goal) if start not in held else None
    if path is None:
        return False
    for k, cell in enumerate(path):
        build.event(r * 10 + (k > 0), r, cell, seconds=0.0, sizes=(1,))
    held[goal] = r
    return True


def _free_path(graph, held: dict[int, int], robot: int, start: int, goal: int) -> list[int] | None:
    """A shortest path over cells no other robot holds, or None."""
    if held.get(goal, robot) != robot:
        return None
    before = {start: start}
    frontier = [start]
    while frontier and goal not in before:
        nxt = []
        for a in frontier:
            for b in graph.successors(a):
                if b not in before and held.get(b, robot) == robot:
                    before[b] = a
                    nxt.append(b)
        frontier = nxt
    if goal not in before:
        return None
    path = [goal]
    while path[-1] != start:
        path.append(before[path[-1]])
    return path[::-1]


def cells_are_exclusive(trace: Trace, outside: set[int]) -> bool:
    """Whether no two robots share a grid cell at any state of ``trace`` (an
    independent check from the trace's own records: each snapshot, then
    each move onto a cell against the cells held at that moment)."""
    snaps = {s.index: s for s in trace.snapshots}
    held: dict[int, int] = {}  # cell -> robot
    at: dict[int, int] = {}  # robot -> cell
    for e in trace.events:
        if e.index in snaps or not at:
            s = snaps.get(e.index)
            robots, cells = (s.robots, s.cells) if s else (trace.header.robots, trace.header.start)
            at = dict(zip(robots, cells))
            held = {c: r for r, c in at.items() if c not in outside}
            if len(held) != sum(1 for c in cells if c not in outside):
                return False
        if e.robot is None or e.target is None:
            continue
        if held.get(e.target, e.robot) != e.robot:
            return False
        held.pop(at[e.robot], None)
        at[e.robot] = e.target
        if e.target not in outside:
            held[e.target] = e.robot
    return True
