"""The banker's test, fast: cached free paths and reuse of the last completion order.

"Can robot k finish alone while the robots in P wait?" depends only on k's
state and on the cells of P that k's remaining model can reach, so answers
are cached under that key.  Consecutive states differ in one robot, so the
previous completion order usually still works; it is checked first (linear
in robots) before the greedy search runs.
"""

from __future__ import annotations

from typing import Sequence

from .blocking import Completion, _needs, free_path
from .conflicts import MutexTable
from .robot import RobotAutomaton


class CompletionGuard:
    """Decides :class:`~.blocking.Completion` for global states of a robot set."""

    def __init__(self, mutex: MutexTable) -> None:
        self.mutex = mutex
        self.obstacles: frozenset[int] = frozenset()
        self._models: dict[int, RobotAutomaton] = {}
        self._reach: dict[tuple[int, int], frozenset[int]] = {}
        self._free: dict[tuple, tuple[bool, int | None]] = {}
        self._last: tuple[int, ...] = ()

    def install(self, rm: RobotAutomaton) -> None:
        self._models[rm.robot] = rm
        self._reset()

    def remove(self, rid: int) -> None:
        self._models.pop(rid, None)
        self._reset()

    def _reset(self) -> None:
        self._reach.clear()
        self._free.clear()
        self._last = ()

    def reach_cells(self, rid: int, s: int) -> frozenset[int]:
        """Cells robot ``rid`` can still enter from state ``s`` (guarded cells only).

        The cell it stands on counts only when a later state returns to it
        (a later task passing the same cell)."""
        key = (rid, s)
        got = self._reach.get(key)
        if got is None:
            rm = self._models[rid]
            g = rm.automaton
            seen = {s}
            todo = [s]
            while todo:
                u = todo.pop()
                for t in g.delta[u].values():
                    if t not in seen:
                        seen.add(t)
                        todo.append(t)
            got = self._reach[key] = self.mutex.cells_of(rid, {rm.cells[t] for t in seen if t != s})
        return got

    def free(self, rid: int, s: int, held: dict[int, int]) -> tuple[bool, int | None]:
        """Can ``rid`` reach delivery from ``s`` while the robots of ``held``
        (robot -> cell) stay where they are?"""
        reach = self.reach_cells(rid, s)
        blockers = self.mutex.blocked(rid, reach, held.items()) | (self.obstacles & reach)
        key = (rid, s, blockers)
        got = self._free.get(key)
        if got is None:
            if len(self._free) > 4096:
                self._free.clear()
            got = self._free[key] = self._search(rid, s, blockers)
        return got

    def _search(self, rid: int, s: int, blockers: frozenset[int]) -> tuple[bool, int | None]:
        rm = self._models[rid]
        path = free_path(rm.automaton, rm.cells, s, blockers.__contains__)
        return path is not None, (path[0] if path else None)

    def check(self, ids: Sequence[int], state: tuple[int, ...]) -> Completion:
        pending = {r: s for r, s in zip(ids, state) if s not in self._models[r].automaton.marked}
        if not pending:
            return Completion((), None)
        if set(self._last) == set(pending):
            got = self._try_order(self._last, pending)
            if got is not None:
                return got
        got = self._greedy(pending)
        if got.order is not None:
            self._last = got.order
        return got

    def _held(self, pending: dict[int, int]) -> dict[int, int]:
        return {r: self._models[r].cells[s] for r, s in pending.items()}

    def _try_order(self, order: Sequence[int], pending: dict[int, int]) -> Completion | None:
        held = self._held(pending)
        first = None
        for r in order:
            held.pop(r, None)
            ok, lab = self.free(r, pending[r], held)
            if not ok:
                return None
            if first is None and lab is not None:
                first = (r, lab)
        return Completion(tuple(order), first)

    def _greedy(self, pending: dict[int, int]) -> Completion:
        left = dict(pending)
        held = self._held(left)
        order: list[int] = []
        first = None
        while left:
            for r in sorted(left):
                c = held.pop(r)
                ok, lab = self.free(r, left[r], held)
                if ok:
                    order.append(r)
                    del left[r]
                    if first is None and lab is not None:
                        first = (r, lab)
                    break
                held[r] = c
            else:
                stuck = [(r, self._models[r].automaton, self._models[r].cells, s) for r, s in sorted(left.items())]
                return Completion(None, None, tuple(sorted(left)), _needs(stuck, self.mutex, self.obstacles))
        return Completion(tuple(order), first)
