"""The greedy elimination walk of a completion order (:meth:`.order.CompletionOrder.check`)."""

from __future__ import annotations

import heapq
from bisect import bisect_right
from typing import TYPE_CHECKING

from .witness import Blocked, _Edit, _Plan

if TYPE_CHECKING:
    from .order import CompletionOrder


class _Walk:
    """The greedy elimination of :meth:`CompletionOrder._walk`.

    Robots finish in the order, from key ``low`` on.  A robot nothing new is
    in the way of finishes as before and is not even visited; the robots
    visited, in key order, are those that may have to change: the mover, the
    robots whose witness enters the mover's new cell or the cell of a robot
    that had to wait (deferred), and the robots holding a cell a deferred
    robot waits for.  A deferred robot tries again when such a cell is freed
    and then finishes right there (a new key)."""

    def __init__(self, order: CompletionOrder, plan: _Plan, a: int | None, ky: float, low: float) -> None:
        self.o = order
        self.plan = plan
        self.a = a
        self.ky = ky
        self.current = low
        self.deferred: dict[int, set[int]] = {}  # robot -> cells in its way
        self.finished: set[int] = set()
        self.done: list[tuple[int, float | None, _Edit | None]] = []  # (robot, finished after key, edit)
        self._heap: list[tuple[float, int]] = []
        self._queued: set[int] = set()
        self.visited = 0

    def run(self) -> bool:
        p, o = self.plan, self.o
        b = p.holds
        assert b is not None
        self._push(p.robot)
        for x in o.uses.get(b, ()):
            if x != p.robot and self.low_or_more(x) and o.key[x] < self.ky:
                self._push(x)
        passed = False
        while self._heap:
            k, z = heapq.heappop(self._heap)
            self.visited += 1
            if self.visited > self.o.walk_limit:
                return False
            self.current = k
            passed = passed or z == p.robot
            self.finish(z)
            if passed and not self.deferred:
                return True
        return not self.deferred and passed

    def low_or_more(self, r: int) -> bool:
        return self.key_of(r) >= self.current

    def key_of(self, r: int) -> float:
        return self.ky if r == self.plan.robot else self.o.key[r]

    def _push(self, r: int) -> None:
        if r in self._queued or r in self.finished or r in self.deferred:
            return
        k = self.key_of(r)
        if k < self.current:
            return  # it has finished already, as before
        self._queued.add(r)
        heapq.heappush(self._heap, (k, r))

    def remaining(self, h: int) -> bool:
        if h in self.deferred:
            return True
        if h in self.finished:
            return False
        return self.key_of(h) > self.current or (h in self._queued and self.key_of(h) == self.current)

    def holders(self, c: int) -> list[int]:
        p = self.plan
        hs = [h for h in self.o.occ.get(c, []) if h != p.robot]
        return hs + [p.robot] if c == p.holds else hs

    def cell_of(self, rid: int) -> int | None:
        return self.plan.holds if rid == self.plan.robot else self.o.holds.get(rid)

    def blocked(self, rid: int) -> Blocked:
        p = self.plan
        return self.o._blocked_by(rid, self.remaining, p.robot, self.a, p.holds)

    def finish(self, z: int) -> None:
        """z's way past the robots still remaining: its witness if nothing new
        is in its way, a repair, or z waits (deferred)."""
        self._queued.discard(z)
        o, p = self.o, self.plan
        if z == p.robot:
            edit = o._own_edit(z, p.state, self.blocked(z))
            if edit is None or self._own_crosses(edit):
                path, met = o._search(z, p.state, self.blocked(z))
                if path is None:
                    self._defer(z, met)
                    return
                edit = _Edit(p.state, tuple(path[1:]), None, head=True, full=True)
            self._eliminate(z, None, edit)
            return
        new = [c for c in self._new_cells(z) if c in o.wit[z].at]
        if not new:
            self._eliminate(z, None, None)
            return
        edit, met = o._detour(z, new, self.blocked(z))
        if edit is None:
            self._defer(z, met)
        else:
            self._eliminate(z, None, edit)

    def _defer(self, z: int, met: set[int]) -> None:
        """z waits: the holders of the cells in its way are visited, and so are
        the robots whose witness enters z's cell (z is now after them)."""
        self.deferred[z] = met
        for c in met:
            for h in self.holders(c):
                self._push(h)
        held = self.cell_of(z)
        for x in self.o.uses.get(held, ()) if held is not None else ():
            self._push(x)

    def _new_cells(self, z: int) -> list[int]:
        """Cells that were not in z's way before and are now: the mover's new
        cell while it remains, and the cells of deferred robots."""
        p = self.plan
        out = [self.cell_of(d) for d in self.deferred]
        if p.robot != z and p.robot not in self.deferred and self.remaining(p.robot):
            out.append(p.holds)
        clash = self.o.mutex.clash
        return [c for c in out if c is not None and clash(z, self._holder(c), c)]

    def _holder(self, c: int) -> int:
        hs = self.holders(c)
        return hs[-1] if hs else -1

    def _own_crosses(self, edit: _Edit) -> bool:
        """The mover's witness was checked against no one when it held no cell."""
        p, o = self.plan, self.o
        cells = o.models[p.robot].cells
        blocked = self.blocked(p.robot)
        return any(blocked(cells[s]) for s in o._edited(p.robot, edit)[1:])

    def _eliminate(self, z: int, k: float | None, edit: _Edit | None) -> None:
        """z finishes (at its own place, or at ``k``); robots that were waiting
        for its cell try again, and finish right after it when they can."""
        self.done.append((z, k, edit))
        self.finished.add(z)
        freed = [self.cell_of(z)]
        while freed:
            c = freed.pop()
            for w in sorted(w for w, cells in self.deferred.items() if c in cells):
                if w not in self.deferred:
                    continue
                state = self.plan.state if w == self.plan.robot else self.o.state[w]
                path, met = self.o._search(w, state, self.blocked(w))
                if path is None:
                    self.deferred[w] = met
                    for cell in met:
                        for h in self.holders(cell):
                            self._push(h)
                    continue
                del self.deferred[w]
                self.done.append((w, self.current, _Edit(state, tuple(path[1:]), None, head=True, full=True)))
                self.finished.add(w)
                freed.append(self.cell_of(w))

    def new_keys(self) -> dict[int, float]:
        """Keys for the robots that finished after a robot of the order (woken
        deferred ones), spread between that robot's key and the next one."""
        keys = self.o.keys
        after: dict[float, list[int]] = {}
        for r, k, _ in self.done:
            if k is not None:
                after.setdefault(k, []).append(r)
        out = {}
        for k, robots in after.items():
            i = bisect_right(keys, k)
            high = keys[i] if i < len(keys) else k + 1.0
            if self.plan.robot not in self.o.key and self.ky > k:
                high = min(high, self.ky)
            step = (high - k) / (len(robots) + 1)
            for j, r in enumerate(robots):
                out[r] = k + step * (j + 1)
        return out
