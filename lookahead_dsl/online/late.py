"""The ``late`` choice with robots moving at once: late robots first, and others
hold off from their way.

With robots moving at once (:mod:`.parallel`) the makespan is set by the
robot that finishes last.  Every model move goes one step nearer the goal,
so a robot cannot step aside: two robots that must pass each other in a
corridor one cell wide cannot both be in it, and the banker's guard keeps
the second one out until the first has left.  A robot waiting at the mouth
of such a corridor waits for every robot that enters it from the other end
before it gets in, however many moves it still has to make.

The ``late`` choice asks the waiting robots in the order of their lateness
(most moves still to make first, then the one that has waited longest,
then the smallest id), and a waiting robot r that is later than robot x
holds x off: x may not start a move into a cell that every way of r to
delivery passes (r's *must-pass* cells), coming from outside them, when
every way of x from there passes r's cell or one of r's must-pass cells
between r and that cell (x would meet r head on), and x would still
finish before r after waiting for r to pass (x's moves left from there plus
r's moves to that cell are fewer than r's moves left).  r does not hold off
a robot it waits for (one the banker's guard or the pair rule names as in
its way), nor one for more ticks than r's moves to that cell; a robot held
off, and the robot holding it off, are asked again at every tick.  Robots already on
r's way move on, so the corridor empties and r gets in.  Holding a move off
only refuses it: the safety rules are untouched.  When nothing is under way
and no robot may start, everyone is asked again with no robot held off
(before the rescue), so the rule never stops a run that could go on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

# A waiting robot's ways are searched over at most this many model states; a
# larger search gives up and the robot holds nobody off.
WAY_STATES = 20_000


@dataclass(frozen=True)
class Way:
    """Where a robot's ways to delivery go from one state: ``reach``, every
    cell of some way, with the fewest moves to it; ``must``, the cells every
    way enters, with the moves after which it does (the current cell aside)."""

    reach: dict[int, int]
    must: dict[int, int]


def ways_from(model: Any, state: int, exempt: frozenset[int], limit: int = WAY_STATES) -> Way | None:
    """The :class:`Way` of ``model`` from ``state`` over the grid cells (not
    ``exempt``); None when the search passes ``limit`` states.

    Every move goes one step nearer delivery, so the states reachable in k
    moves form a level; a cell is must-pass when a level's states all stand
    on it."""
    g, cells = model.automaton, model.cells
    level = [state]
    seen = {state}
    reach: dict[int, int] = {}
    must: dict[int, int] = {}
    k = 0
    while level:
        k += 1
        nxt: list[int] = []
        for s in level:
            for t in g.delta[s].values():
                if t not in seen:
                    seen.add(t)
                    nxt.append(t)
        if len(seen) > limit:
            return None
        here = {cells[t] for t in nxt} - exempt
        for c in here:
            reach.setdefault(c, k)
        if len(here) == 1 and len({cells[t] for t in nxt}) == 1:
            must.setdefault(next(iter(here)), k)
        level = nxt
    return Way(reach, must)


class LateRule:
    """Which waiting robots hold a move off (see the module docstring).

    ``dist[r][s]`` is robot r's moves left from state s; ``exempt`` the
    cells no rule holds (the waiting area, the delivery)."""

    def __init__(self, models: Mapping[int, Any], dist: Mapping[int, Sequence[int]], exempt: frozenset[int]) -> None:
        self.models = models
        self.dist = dist
        self.exempt = exempt
        self.since: dict[int, int] = {}  # waiting robot -> the tick it began to wait
        self.state: dict[int, int] = {}  # waiting robot -> its state
        self.ways: dict[int, Way] = {}  # waiting robot -> its ways
        self.by_cell: dict[int, set[int]] = {}  # cell -> waiting robots some way of which enters it
        self.held: dict[int, dict[int, int]] = {}  # waiting robot -> robots it held off -> since
        self._cache: dict[tuple[int, int], Way | None] = {}

    def key(self, rid: int, state: int, tick: int) -> tuple[int, int, int]:
        """Lateness, the latest smallest: most moves left, longest wait, smallest id."""
        return (-self.dist[rid][state], self.since.get(rid, tick) - tick, rid)

    def _ways(self, rid: int, state: int) -> Way | None:
        """Robot ``rid``'s ways from ``state`` (cached)."""
        if (rid, state) not in self._cache:
            self._cache[(rid, state)] = ways_from(self.models[rid], state, self.exempt)
        return self._cache[(rid, state)]

    def waits(self, rid: int, state: int, tick: int) -> None:
        """Robot ``rid`` was asked at ``state`` and may not move."""
        if rid in self.since and self.state[rid] == state:
            return
        self.moves(rid)
        self.since[rid] = tick
        self.state[rid] = state
        ways = self._ways(rid, state)
        if ways is not None:
            self.ways[rid] = ways
            for c in ways.reach:
                self.by_cell.setdefault(c, set()).add(rid)

    def moves(self, rid: int) -> set[int]:
        """Robot ``rid`` starts a move (it waits no more): the robots it held off."""
        self.since.pop(rid, None)
        self.state.pop(rid, None)
        gone = self.ways.pop(rid, None)
        for c in gone.reach if gone is not None else ():
            got = self.by_cell.get(c)
            if got is not None:
                got.discard(rid)
                if not got:
                    del self.by_cell[c]
        return set(self.held.pop(rid, {}))

    def held_off(self) -> set[int]:
        """The robots held off now and those that hold them off (asked again
        at the next tick, the latest first)."""
        return {x for xs in self.held.values() for x in xs} | set(self.held)

    def holds_off(
        self, rid: int, target: int, src: int, dst: int, tick: int, waits_for: Callable[[int, int], bool]
    ) -> int | None:
        """The waiting robot later than ``rid`` that holds off its move from
        cell ``src`` to ``dst`` (state ``target``), or None; ``waits_for(r,
        x)``: robot r waits for robot x (then x is not held off by r)."""
        if dst in self.exempt:
            return None
        mine: dict[int, int] | None = None
        me = self.key(rid, target, tick)
        for r in sorted(self.by_cell.get(dst, ())):
            if r == rid or self.key(r, self.state[r], tick) >= me:
                continue
            way = self.ways[r]
            if src in way.must:
                continue  # already in r's way: it moves on
            ahead = way.reach[dst]
            if self.dist[rid][target] + ahead >= self.dist[r][self.state[r]]:
                continue  # held off until r passes, rid would finish after r
            since = self.held.get(r, {}).get(rid, tick)
            if tick - since > ahead or waits_for(r, rid):
                continue  # held off long enough, or r waits for rid
            if mine is None:
                got = self._ways(rid, target)
                mine = got.must if got is not None else {}
            here = self.models[r].cells[self.state[r]]
            if here in mine or any(way.must.get(c, ahead) < ahead for c in mine):
                self.held.setdefault(r, {}).setdefault(rid, tick)
                return r
        return None
