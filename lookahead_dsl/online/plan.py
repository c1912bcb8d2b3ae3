"""``guard plan``: a timed plan of every robot, and each cell's visits in its order.

The banker's test (:mod:`.order`) proves that the robots can finish *one at
a time*.  A timed plan proves more: that they can finish *together*.
:func:`timed_plan` plans the robots one after another, most grid moves
first, each along its own model (its shortest paths), waiting where it must
(in the waiting area for free), around the cells the robots planned before
it hold at each tick: a robot holds its cell while it waits and both cells
while it moves, the rule the run keeps.  A robot can always wait in the
waiting area until the grid is empty, so every robot gets a plan.

The plan is then run as an order, not as a timetable: each grid cell's
visits (robots entering it) come in the order of their planned ticks, and a
robot may enter a cell only as its next visitor, once the cell is empty
(:class:`PlanOrder`).  Delays do not matter (a real robot may be slow or
fast): the move planned earliest among those not yet made can always start,
since every move planned before it has been made and its cell's earlier
visitors have left.  So the order is a completion witness the supervisor
keeps with no search at all: a decision is a few table look-ups.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass
from typing import Mapping, Sequence

from .policy import moves_to_marker
from .robot import RobotAutomaton, initial_state

TICK_LIMIT = 1 << 20  # ticks a plan may span (a cell's ticks are kept as cell * TICK_LIMIT + tick)


class PlanError(ValueError):
    """No plan: robots on the grid stand in each other's only ways, or a
    robot cannot reach its delivery."""


@dataclass(frozen=True)
class Step:
    """One planned move: robot state ``source`` to ``target`` by ``label``,
    starting at ``tick`` (moves in and out take no tick)."""

    label: int
    source: int
    target: int
    tick: int


def grid_moves_left(rm: RobotAutomaton, exempt: frozenset[int]) -> list[int]:
    """Fewest grid moves from each state to delivery (moves in and out are free)."""
    cells = rm.cells
    return moves_to_marker(
        rm.automaton.delta, rm.automaton.marked, lambda s, t: cells[s] in exempt or cells[t] in exempt
    )


def timed_plan(
    models: Mapping[int, RobotAutomaton],
    exempt: frozenset[int],
    start: Mapping[int, int] | None = None,
    obstacles: frozenset[int] = frozenset(),
) -> dict[int, list[Step]]:
    """Every robot's moves with their ticks, planned one robot after another
    (see the module docstring); ``start``: each robot's state (default: its
    initial state); ``obstacles``: cells no robot enters.

    Robots on the grid come first, each standing where it is until planned
    (one that cannot get past those still standing waits for the next round);
    then the others, most grid moves left first, then by id.
    :class:`PlanError` when no robot of a round can be planned."""
    left = {r: grid_moves_left(rm, exempt) for r, rm in models.items()}
    state = {r: (start[r] if start is not None else initial_state(rm)) for r, rm in models.items()}
    taken: set[int] = set()  # cell * TICK_LIMIT + tick, held
    out: dict[int, list[Step]] = {}
    standing = {r: models[r].cells[s] for r, s in state.items() if models[r].cells[s] not in exempt}
    order = sorted(models, key=lambda r: (-left[r][state[r]], r))
    horizon = 0  # the last tick a planned robot holds a cell

    def plan(r: int) -> None:
        nonlocal horizon
        steps = _plan_one(
            models[r], exempt, left[r], state[r], taken, obstacles | frozenset(standing.values()), horizon
        )
        _reserve(models[r].cells, exempt, steps, taken)
        out[r] = steps
        if steps:
            horizon = max(horizon, steps[-1].tick + 1)

    todo = [r for r in order if r in standing]
    while todo:  # rounds of the robots on the grid
        failed: list[int] = []
        for r in todo:
            mine = standing.pop(r)
            try:
                plan(r)
            except PlanError:
                standing[r] = mine
                failed.append(r)
        if len(failed) == len(todo):
            raise PlanError(f"robots {', '.join(map(str, failed))} stand in each other's ways")
        todo = failed
    for r in order:
        if r not in out:
            plan(r)
    return out


def _reserve(cells: Sequence[int], exempt: frozenset[int], steps: list[Step], taken: set[int]) -> None:
    """Hold the cells of a robot's planned steps at their ticks: its cell from
    the tick it got there to the tick it leaves, and both cells of a grid move."""
    since = 0  # the tick the robot is in its current cell from
    for st in steps:
        a, b = cells[st.source], cells[st.target]
        if a not in exempt:
            for t in range(since, st.tick + 1):
                taken.add(a * TICK_LIMIT + t)
        if a in exempt or b in exempt:
            since = st.tick  # a move in or out takes no tick
        else:
            taken.add(b * TICK_LIMIT + st.tick)
            since = st.tick + 1


def _plan_one(
    rm: RobotAutomaton,
    exempt: frozenset[int],
    left: list[int],
    s0: int,
    taken: set[int],
    standing: frozenset[int] = frozenset(),
    horizon: int = 0,
) -> list[Step]:
    """The earliest delivery of one robot from state ``s0`` at tick 0 around
    ``taken`` and the cells ``standing`` (robots not planned yet), and of
    those the one with the fewest ticks on the grid (it waits outside rather
    than in other robots' way): A* over (state, tick) with that second
    cost, ties to the later tick.  After ``horizon`` nothing is held but
    ``standing``: a robot that cannot deliver by then plus one tick per
    state never will (:class:`PlanError`)."""
    delta, cells, marked = rm.automaton.delta, rm.cells, rm.automaton.marked
    T = TICK_LIMIT
    last = horizon + len(delta) + 1
    if s0 in marked:
        return []
    # per state: its cell's key base (None off the grid) and its moves
    base = [None if c in exempt else c * T for c in cells]
    succ = [tuple(d.items()) for d in delta]
    blocked = {s for s, c in enumerate(cells) if c in standing}
    parent: dict[int, tuple[int, int]] = {}  # state * T + tick -> (state * T + tick, label or -1)
    best: dict[int, int] = {s0 * T: 0}  # state * T + tick -> fewest ticks on the grid
    seen: set[int] = set()
    heap: list[tuple[int, int, int, int]] = [(left[s0], 0, 0, s0)]  # (estimate, grid ticks, -tick, state)
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        _, g, negt, s = pop(heap)
        t = -negt
        node = s * T + t
        if node in seen:
            continue
        seen.add(node)
        if s in marked:
            return _steps(parent, node, s0 * T)
        b = base[s]
        if b is not None and (b + t in taken or s in blocked):
            continue
        if t >= last:
            continue
        # wait (in the waiting area for free)
        if b is None or b + t + 1 not in taken:
            key, g2 = node + 1, g if b is None else g + 1
            if key not in seen and g2 < best.get(key, T):
                best[key] = g2
                parent[key] = (node, -1)
                push(heap, (t + 1 + left[s], g2, -t - 1, s))
        for label, s2 in succ[s]:
            b2 = base[s2]
            if b is None or b2 is None:
                key, g2, t2 = s2 * T + t, g, t  # a move in or out takes no tick
            elif b2 + t in taken:
                continue
            else:
                key, g2, t2 = s2 * T + t + 1, g + 1, t + 1
            if key not in seen and g2 < best.get(key, T):
                best[key] = g2
                parent[key] = (node, label)
                push(heap, (t2 + left[s2], g2, -t2, s2))
    raise PlanError(f"robot {rm.robot} cannot reach its delivery")


def _steps(parent: dict[int, tuple[int, int]], node: int, start: int) -> list[Step]:
    T = TICK_LIMIT
    out: list[Step] = []
    while node != start:
        prev, label = parent[node]
        if label >= 0:
            out.append(Step(label, prev // T, node // T, prev % T))
        node = prev
    out.reverse()
    return out


class Plan:
    """A timed plan (:func:`timed_plan`) and each grid cell's visits in its
    order: ``steps[r]`` robot r's moves; ``visits[c]`` the (robot, step
    index) of every move into cell c, by planned tick; ``at[r][s]`` the index
    of robot r's step from state s."""

    def __init__(
        self,
        models: Mapping[int, RobotAutomaton],
        exempt: frozenset[int],
        state: Mapping[int, int],
        obstacles: frozenset[int] = frozenset(),
    ) -> None:
        self.models = models
        self.exempt = exempt
        self.steps = timed_plan(models, exempt, state, obstacles)
        self.at = {r: {st.source: i for i, st in enumerate(steps)} for r, steps in self.steps.items()}
        visits: dict[int, list[tuple[int, int, int]]] = {}  # cell -> (tick, robot, step index)
        for r, steps in self.steps.items():
            for i, st in enumerate(steps):
                c = self.entered(r, i)
                if c is not None:
                    visits.setdefault(c, []).append((st.tick, r, i))
        self.visits = {c: [(r, i) for _, r, i in sorted(v)] for c, v in visits.items()}
        self.place = {v: k for vs in self.visits.values() for k, v in enumerate(vs)}  # visit -> its place

    def entered(self, rid: int, i: int) -> int | None:
        """The grid cell robot ``rid``'s step ``i`` enters (None: it stays on
        the cell, or goes off the grid)."""
        st, cells = self.steps[rid][i], self.models[rid].cells
        c = cells[st.target]
        return None if c in self.exempt or c == cells[st.source] else c

    def permitted(self, state: Mapping[int, int]) -> dict[int, int]:
        """At the robots' ``state`` (reached keeping the order), each robot's
        planned step that may happen now: robot -> label.  A robot off its
        plan has none."""
        cells = {r: self.models[r].cells[s] for r, s in state.items()}
        inside = {c for c in cells.values() if c not in self.exempt}
        out = {}
        for r, s in state.items():
            i = self.at[r].get(s)
            if i is None:
                continue
            c = self.entered(r, i)
            if c is not None:
                if c in inside:
                    continue
                k = self.place[(r, i)]
                if k > 0 and not self._left(*self.visits[c][k - 1], state):
                    continue
            out[r] = self.steps[r][i].label
        return out

    def _left(self, rid: int, i: int, state: Mapping[int, int]) -> bool:
        """Whether robot ``rid`` has made its step ``i`` (and so, its cell being
        empty, left the cell it entered)."""
        j = self.at[rid].get(state[rid])
        return j is None or j > i


class PlanOrder:
    """The visits of every grid cell in the order of a timed plan, kept up to
    date as moves start and end (see the module docstring).

    A robot's next move is its plan's next step; it may start when its target
    is off the grid, or when the robot is that cell's next visitor and no
    robot is in the cell (a moving robot is in both its cells)."""

    def __init__(
        self,
        models: Mapping[int, RobotAutomaton],
        exempt: frozenset[int],
        state: Mapping[int, int],
        moving: Mapping[int, int] | None = None,
        obstacles: frozenset[int] = frozenset(),
    ) -> None:
        """``state``: every robot's state; ``moving``: robots under way and the
        state they are moving to (planned from there; their cells stay held
        until :meth:`ended`)."""
        self.models = models
        self.exempt = exempt
        after = dict(state)
        after.update(moving or {})
        self.plan = Plan(models, exempt, after, obstacles)
        self.steps = self.plan.steps
        self.visits = self.plan.visits
        self.next: dict[int, int] = {r: 0 for r in models}  # robot -> index of its next step
        self.head: dict[int, int] = {c: 0 for c in self.visits}  # cell -> index of its next visit
        self.inside: dict[int, set[int]] = {}  # cell -> robots in it
        for r, s in state.items():
            self._enter(r, models[r].cells[s])
        for r, s in (moving or {}).items():
            self._enter(r, models[r].cells[s])

    def _enter(self, r: int, c: int) -> None:
        if c not in self.exempt:
            self.inside.setdefault(c, set()).add(r)

    def next_move(self, rid: int) -> int | None:
        """The label of robot ``rid``'s next planned move (None when it has none)."""
        steps, i = self.steps[rid], self.next[rid]
        return steps[i].label if i < len(steps) else None

    def may_start(self, rid: int, label: int) -> bool:
        """Whether robot ``rid``'s move ``label`` keeps the order: its next step,
        into a cell off the grid or one it is next to visit and nobody is in."""
        steps, i = self.steps[rid], self.next[rid]
        if i >= len(steps) or steps[i].label != label:
            return False
        c = self.plan.entered(rid, i)
        if c is None:
            return True
        visits, k = self.visits[c], self.head[c]
        return k < len(visits) and visits[k] == (rid, i) and not self.inside.get(c)

    def waiting_for(self, c: int) -> int | None:
        """The robot that is next to visit cell ``c`` (None when nobody is)."""
        visits = self.visits.get(c)
        k = self.head.get(c, 0)
        return visits[k][0] if visits is not None and k < len(visits) else None

    def started(self, rid: int) -> None:
        """Robot ``rid``'s next step has started (it is in both cells now)."""
        i = self.next[rid]
        self.next[rid] = i + 1
        c = self.plan.entered(rid, i)
        if c is not None:
            self.head[c] += 1
            self._enter(rid, c)

    def ended(self, rid: int, source: int, target: int) -> int | None:
        """Robot ``rid``'s move from state ``source`` to ``target`` has ended: it
        left its old cell.  The robot next to visit that cell, if any."""
        cells = self.models[rid].cells
        a = cells[source]
        if a in self.exempt or a == cells[target]:
            return None
        got = self.inside.get(a)
        if got is not None:
            got.discard(rid)
            if not got:
                del self.inside[a]
        return self.waiting_for(a)
