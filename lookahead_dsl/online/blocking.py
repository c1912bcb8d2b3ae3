"""Blocking: why gamma(q) is empty, and a cheap test that a delivery is still possible.

The banker's-style test itself is :class:`~.guard.CompletionGuard`
(docs/online.md, blocking); this module holds its answer
(:class:`Completion`) and the explanations.  The test: is there an order
in which the robots can finish one at a time, each along its own model to
delivery while every other robot waits where it stands?
Finishing a robot only frees cells, so a greedy search decides it in
O(robots^2 x model size).  It is sufficient, not necessary, for a delivery
to be reachable: a state that passes it can always be completed, and the
first robot of the order can always take one step that keeps it passing.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Callable, Sequence

from ..automata.automaton import Automaton
from .conflicts import MutexTable
from .synthesis import GroupSupervisor


@dataclass(frozen=True)
class Completion:
    """The outcome of the banker's test at one state."""

    order: tuple[int, ...] | None  # robot ids in a finishing order, or None
    first_move: tuple[int, int] | None  # (robot id, label) that starts the order
    stuck: tuple[int, ...] = ()  # robots that cannot finish alone (when order is None)
    needs: tuple[tuple[int, int, int], ...] = ()  # (robot, cell, held by robot or 0)

    @property
    def possible(self) -> bool:
        return self.order is not None


def free_path(g: Automaton, cells: Sequence[int], start: int, forbidden: Callable[[int], bool]) -> list[int] | None:
    """Labels of a path from ``start`` to a marker state avoiding ``forbidden(cell)``."""
    if start in g.marked:
        return []
    parent: dict[int, tuple[int, int] | None] = {start: None}
    todo = deque([start])
    while todo:
        s = todo.popleft()
        for lab in sorted(g.delta[s]):
            t = g.delta[s][lab]
            if t in parent or forbidden(cells[t]):
                continue
            parent[t] = (s, lab)
            if t in g.marked:
                path = []
                step = parent[t]
                while step is not None:
                    t, label = step
                    path.append(label)
                    step = parent[t]
                return path[::-1]
            todo.append(t)
    return None


# A robot that cannot finish alone: (robot id, its automaton, the cell of each state, its state).
Stuck = tuple[int, Automaton, Sequence[int], int]


def _needs(pending: Sequence[Stuck], mutex: MutexTable, obstacles: frozenset[int]) -> tuple[tuple[int, int, int], ...]:
    """For each stuck robot, the first cell on its model that another robot or an obstacle holds."""
    out = []
    for rid, g, cells, s in pending:
        others = [(r[0], r[2][r[3]]) for r in pending if r[0] != rid]
        seen = {s}
        todo = deque([s])
        found = None
        while todo and found is None:
            u = todo.popleft()
            for lab in sorted(g.delta[u]):
                t = g.delta[u][lab]
                c = cells[t]
                if c in obstacles:
                    found = (rid, c, 0)
                    break
                crowd = mutex.crowds(rid, c, others)
                if crowd:
                    found = (rid, c, next((r for r, at in others if at == c and r in crowd), crowd[0]))
                    break
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
        if found:
            out.append(found)
    return tuple(out)


def describe_completion(c: Completion) -> str:
    """A sentence saying why no robot can finish alone."""
    parts = []
    for rid, cell, holder in c.needs:
        who = f"robot {holder}" if holder else "an obstacle"
        parts.append(f"robot {rid} needs cell {cell} held by {who}")
    return "no robot can finish while the others wait: " + "; ".join(parts)


def _names(robots: Sequence[int]) -> str:
    rs = [str(r) for r in sorted(robots)]
    return "robot " + rs[0] if len(rs) == 1 else "robots " + ", ".join(rs[:-1]) + " and " + rs[-1]


def explain_empties(
    sups: Sequence[GroupSupervisor], n: int, reading: str, attitude: str
) -> tuple[tuple[int, ...], str]:
    """(robots involved, why) for the groups whose SUP(q) is empty: the
    conservative attitude's reason is said once for all the groups it stops."""
    stopped = [g for g in sups if not g.any_marked and attitude == "conservative"]
    found = [explain_empty(g, n, reading, attitude) for g in sups if g not in stopped]
    if len(stopped) == 1:
        found.insert(0, explain_empty(stopped[0], n, reading, attitude))
    elif stopped:
        robots = tuple(sorted(r for g in stopped for r in g.robots))
        sets = ["{" + ", ".join(map(str, sorted(g.robots))) + "}" for g in stopped]
        groups = ", ".join(sets[:-1]) + " and " + sets[-1]
        found.insert(
            0,
            (
                robots,
                f"{_names(robots)}: with the conservative attitude only delivery counts as "
                f"marked, and none of the groups {groups} can deliver within {n} steps",
            ),
        )
    return tuple(sorted({r for inv, _ in found for r in inv})), "; ".join(w for _, w in found)


def explain_empty(sup: GroupSupervisor, n: int, reading: str, attitude: str) -> tuple[tuple[int, ...], str]:
    """(robots involved, why) for a group whose SUP(q) is empty."""
    p = sup
    if not p.any_marked and attitude == "conservative":
        why = (
            f"{_names(p.robots)}: with the conservative attitude only delivery counts as "
            f"marked, and they cannot all deliver within {n} steps"
        )
        return p.robots, why
    involved = sorted(
        {r for pairs in p.collisions.values() for pair in pairs for r in pair}
        | {r for rs in p.obstacle_hits.values() for r in rs}
        | {r for rs in p.crowded.values() for r in rs}
    ) or list(p.robots)
    cells = sorted(p.collisions)
    where = "cell " + str(cells[0]) if len(cells) == 1 else "cells " + ", ".join(map(str, cells))
    scope = f"the ends of their {n}-step windows" if reading == "window" else f"{n} events ahead"
    bits = []
    breaches = [f"two robots in one cell ({where})"] if cells else []
    if p.crowded:
        entries = sorted(p.crowded)
        into = "cell " + str(entries[0]) if len(entries) == 1 else "cells " + ", ".join(map(str, entries))
        breaches.append(f"more robots in a zone than it holds (entering {into})")
    if breaches:
        bits.append(f"every way to reach {scope} puts " + " or ".join(breaches))
    if p.obstacle_hits:
        bits.append("blocked cells " + ", ".join(map(str, sorted(p.obstacle_hits))) + " are in the way")
    return tuple(involved), f"{_names(involved)}: " + "; ".join(bits or ["no marked state is reachable"])
