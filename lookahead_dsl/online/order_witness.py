"""A completion order's witnesses kept up to date, and the searches that find them.

:class:`WitnessBook` is the part of :class:`~.order.CompletionOrder` that
edits witnesses (linked paths to delivery, :mod:`.witness`), keeps the index
cell -> robots whose witness enters it, and searches a robot's model for a
way to delivery (depth first along the old witness) or a detour that joins
it again (breadth first, bounded by :data:`DETOUR_STATES`).
"""

from __future__ import annotations

from bisect import bisect_right
from typing import Callable, Mapping, Sequence

from .robot import RobotAutomaton
from .witness import Blocked, _Edit, _successors, _Witness

# A detour search that has looked at this many states gives up: the move
# waits (the test errs on the safe side) instead of taking long.
DETOUR_STATES = 400


class WitnessBook:
    """Witnesses, their index and searches (a base of :class:`~.order.CompletionOrder`)."""

    models: Mapping[int, RobotAutomaton]
    wit: dict[int, _Witness]
    uses: dict[int, set[int]]
    key: dict[int, float]
    searches: int
    _rank: dict[int, Sequence[int] | range]
    _guarded: dict[int, frozenset[int]]
    _ahead: dict[int, tuple[list[int], list[int]]]  # robot -> its cut states by rank: (ranks, states)

    # -- witnesses ---------------------------------------------------------------

    def _witness(self, rid: int, path: Sequence[int]) -> _Witness:
        return _Witness(path, self.models[rid].cells, self._guarded[rid])

    def _index(self, rid: int) -> None:
        for c in self.wit[rid].at:
            self.uses.setdefault(c, set()).add(rid)

    def _unindex(self, rid: int) -> None:
        w = self.wit.get(rid)
        for c in w.at if w is not None else ():
            users = self.uses.get(c)
            if users is not None:
                users.discard(rid)
                if not users:
                    del self.uses[c]

    def _apply_edit(self, rid: int, e: _Edit) -> None:
        w = self.wit.get(rid)
        indexed = rid in self.key
        if w is None or e.full:
            if w is not None and indexed:
                self._unindex(rid)
            self.wit[rid] = self._witness(rid, (e.start,) + e.states)
            if indexed:
                self._index(rid)
            return
        cells, guarded = self.models[rid].cells, self._guarded[rid]
        if e.head and e.join is None:  # advance along the witness
            t = w.nxt.pop(w.head)
            del w.prv[t]
            w.head = t
            self._uncount(rid, w, t, cells[t], guarded, indexed)
            return
        if not e.head and e.join is None:
            return  # nothing to repair
        s = w.head if e.head else e.start
        assert e.join is not None
        while s != e.join:  # drop the old stretch up to the join
            t = w.nxt.pop(s)
            del w.prv[t]
            if t != e.join:
                self._uncount(rid, w, t, cells[t], guarded, indexed)
            s = t
        if e.head:
            w.head = e.start
        self._link(rid, w, e.start, e.states, e.join, cells, guarded, indexed)

    def _link(
        self,
        rid: int,
        w: _Witness,
        start: int,
        states: tuple[int, ...],
        join: int | None,
        cells: Sequence[int],
        guarded: frozenset[int],
        indexed: bool,
    ) -> None:
        prev = start
        for s in states + ((join,) if join is not None else ()):
            w.nxt[prev] = s
            w.prv[s] = prev
            if s != join:
                c = cells[s]
                if c in guarded:
                    here = w.at.get(c)
                    if here is None:
                        w.at[c] = [s]
                        if indexed:
                            self.uses.setdefault(c, set()).add(rid)
                    else:
                        here.append(s)
            prev = s

    def _uncount(self, rid: int, w: _Witness, s: int, c: int, guarded: frozenset[int], indexed: bool) -> None:
        if c not in guarded:
            return
        here = w.at[c]
        here.remove(s)
        if here:
            return
        del w.at[c]
        if indexed:
            users = self.uses.get(c)
            if users is not None:
                users.discard(rid)
                if not users:
                    del self.uses[c]

    def _search(self, rid: int, start: int, blocked: Blocked) -> tuple[list[int] | None, set[int]]:
        """A path of ``rid``'s model from ``start`` to delivery avoiding
        ``blocked`` cells, and the blocked cells it met (when a state every
        way passes is blocked, its cell alone)."""
        marked = self.models[rid].automaton.marked
        if start in marked:
            return [start], set()
        ranks, cuts = self._ahead[rid]
        cells = self.models[rid].cells
        for s in cuts[bisect_right(ranks, self._rank[rid][start]) :]:
            if blocked(cells[s]):  # every way passes it: no need to look further
                return None, {cells[s]}
        met: set[int] = set()
        w = self.wit.get(rid)
        return self._dfs(rid, start, blocked, marked.__contains__, set(), met, w.nxt if w is not None else None), met

    def _bfs(
        self, rid: int, start: int, blocked: Blocked, join: Mapping[int, int], above: int, seen: set[int], met: set[int]
    ) -> list[int] | None:
        """Breadth first from ``start`` to the nearest state of the witness
        (``join``: its states after the head) ranked above ``above`` (a detour
        joins the witness again as soon as it can); states already in
        ``seen`` lead nowhere.  Gives up (None) past :data:`DETOUR_STATES`."""
        self.searches += 1
        rm = self.models[rid]
        delta, cells = rm.automaton.delta, rm.cells
        rank = self._rank[rid]
        parent = {start: start}
        frontier = [start]
        seen.add(start)
        while frontier:
            nxt = []
            for u in frontier:
                for t in delta[u].values():
                    if t in seen:
                        continue
                    seen.add(t)
                    c = cells[t]
                    if blocked(c):
                        met.add(c)
                        continue
                    parent[t] = u
                    if t in join and rank[t] > above:
                        path = [t]
                        while path[-1] != start:
                            path.append(parent[path[-1]])
                        return path[::-1]
                    nxt.append(t)
            if len(parent) > DETOUR_STATES:
                return None
            frontier = nxt
        return None

    def _dfs(
        self,
        rid: int,
        start: int,
        blocked: Blocked,
        target: Callable[[int], bool],
        dead: set[int],
        met: set[int],
        prefer: Mapping[int, int] | None,
    ) -> list[int] | None:
        """Depth first from ``start`` to a ``target`` state, along ``prefer``
        where it can; states found to lead nowhere go into ``dead``."""
        self.searches += 1
        rm = self.models[rid]
        delta, cells = rm.automaton.delta, rm.cells
        prefer = prefer or {}
        path = [start]
        options = [_successors(delta[start], prefer.get(start))]
        while options:
            top = options[-1]
            if not top:
                options.pop()
                dead.add(path.pop())
                continue
            t = top.pop()
            if t in dead:
                continue
            c = cells[t]
            if blocked(c):
                met.add(c)
                dead.add(t)
                continue
            path.append(t)
            if target(t):
                return path
            succ = list(delta[t].values())  # the preferred one last (popped first), as _successors
            first = prefer.get(t)
            if first is not None and len(succ) > 1:
                succ.remove(first)
                succ.append(first)
            options.append(succ)
        return None
