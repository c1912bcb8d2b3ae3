"""SUP(q): the supremal controllable, nonblocking part of K(q) inside G(q).

A state survives when it is in K(q), none of its uncontrollable events leads
out of the survivors, and it can reach a marked survivor.  On acyclic
products explored breadth-first (every edge to a later index) one backward
sweep computes that greatest fixpoint exactly, since a state's fate depends
on its successors only; otherwise a worklist over predecessor lists repeats
"remove the non-coreachable states, then the states an uncontrollable event
drives out" until nothing changes.  SUP(q) is what remains reachable from q.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Iterable, Sequence

from .product import Product


@dataclass
class GroupSupervisor:
    """SUP(q) of one group: its surviving edges, the control at q, and what a
    halt report needs from the product (which is not kept: cached supervisors
    would otherwise hold every explored tuple, and the garbage collector's full
    passes over them cost more than the synthesis)."""

    robots: tuple[int, ...]
    edges: dict[int, tuple[tuple[int, int], ...]]  # surviving state -> (label, target)
    size: int
    enabled: tuple[int, ...]  # gamma(q) of the group, sorted
    any_marked: bool  # whether the group product had a marked state at all
    collisions: dict[int, set[tuple[int, int]]]
    obstacle_hits: dict[int, set[int]]
    crowded: dict[int, set[int]] = field(default_factory=dict)  # entry cell -> robots over a zone's capacity

    def after(self, label: int, state: int = 0) -> int | None:
        """The surviving product state that ``label`` leads to from ``state``."""
        for lab, v in self.edges.get(state, ()):
            if lab == label:
                return v if v in self.edges else None
        return None

    def both_orders(self, a: int, b: int) -> bool:
        """From q, ``a`` then ``b`` and ``b`` then ``a`` both stay inside this SUP."""
        for x, y in ((a, b), (b, a)):
            mid = self.after(x)
            if mid is None or self.after(y, mid) is None:
                return False
        return True


def _sweep(p: Product, unc: frozenset[int]) -> list[bool]:
    """Greatest fixpoint on a topologically ordered product, one backward pass."""
    n = p.size
    ok = [False] * n
    succ, marked, bad = p.succ, p.marked, p.bad
    for i in range(n - 1, -1, -1):
        if i in bad:
            continue
        reach = marked[i]
        good = True
        for lab, v in succ[i]:
            if ok[v]:
                reach = True
            elif lab in unc:
                good = False
                break
        ok[i] = good and reach
    return ok


def _worklist(p: Product, unc: frozenset[int]) -> list[bool]:
    """Greatest fixpoint for any product, with predecessor worklists."""
    n = p.size
    pred: list[list[tuple[int, int]]] = [[] for _ in range(n)]
    for i, out in enumerate(p.succ):
        for lab, v in out:
            pred[v].append((i, lab))
    alive = [i not in p.bad for i in range(n)]
    _kill_uncontrollable(pred, alive, unc, [i for i in p.bad])
    while True:
        co = [False] * n
        todo = deque(i for i in range(n) if alive[i] and p.marked[i])
        for i in todo:
            co[i] = True
        while todo:
            v = todo.popleft()
            for u, _ in pred[v]:
                if alive[u] and not co[u]:
                    co[u] = True
                    todo.append(u)
        dead = [i for i in range(n) if alive[i] and not co[i]]
        if not dead:
            return alive
        for i in dead:
            alive[i] = False
        _kill_uncontrollable(pred, alive, unc, dead)


def _kill_uncontrollable(
    pred: Sequence[Sequence[tuple[int, int]]], alive: list[bool], unc: frozenset[int], dead: Iterable[int]
) -> None:
    todo = deque(dead)
    while todo:
        v = todo.popleft()
        for u, lab in pred[v]:
            if lab in unc and alive[u]:
                alive[u] = False
                todo.append(u)


def supervise(p: Product, uncontrollable: frozenset[int] = frozenset()) -> GroupSupervisor:
    """SUP(q) of a group product and its control action gamma(q) at q (state 0)."""
    ok = _sweep(p, uncontrollable) if p.topological else _worklist(p, uncontrollable)
    alive = [False] * p.size
    size = 0
    if p.size and ok[0]:
        alive[0] = True
        todo = [0]
        while todo:
            u = todo.pop()
            size += 1
            for _, v in p.succ[u]:
                if ok[v] and not alive[v]:
                    alive[v] = True
                    todo.append(v)
    enabled = set()
    if p.size:
        for lab, v in p.succ[0]:
            if alive[v] or lab in uncontrollable:
                enabled.add(lab)
        enabled.update(_uncontrollable_out(p, uncontrollable))
    edges = {i: tuple(row) for i, row in enumerate(p.succ) if alive[i]}
    return GroupSupervisor(
        p.robots, edges, size, tuple(sorted(enabled)), any(p.marked), p.collisions, p.obstacle_hits, p.crowded
    )


def _uncontrollable_out(p: Product, unc: frozenset[int]) -> set[int]:
    """Uncontrollable events the plant allows at q, including into K(q)'s holes."""
    if not unc:
        return set()
    out = set()
    for w, x in zip(p.windows, p.states[0]):
        for lab, _ in w.succ[x]:
            if lab in unc:
                out.add(lab)
    return out
