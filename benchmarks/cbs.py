"""A small conflict-based search (CBS) over the robots' own path models.

Benchmark-only.  pymapf (PyPI, 0.9.0) has CBS, but it plans single-goal
paths on a plain grid; our tasks are start -> item (entered from above) ->
goal -> delivery on the shortest-path models of eq. (1)-(3), so this plans
on exactly those automata instead.  Time is discrete; at each tick a robot
takes one move of its model or waits.  Two robots may not be in one grid
cell at one time, and a robot may not enter a cell that another robot left
at the same tick (a moving robot holds both cells, as on the host), which
also rules out swaps.  The waiting area and the delivery hold any number.

The high level is best-first on sum of costs (ties: fewer conflicts), so
the plan is sum-of-costs optimal; its makespan is reported beside the lower
bound max_k(path length of robot k).
"""

from __future__ import annotations

import heapq
from itertools import count
from typing import Sequence


def _low_level(rm, constraints: set[tuple[int, int]], horizon: int, dist: list[int]):
    """Shortest timed path (states per tick) avoiding (cell, t) constraints."""
    g = rm.automaton
    start = g.initial
    goal = next(iter(g.marked))
    tie = count()
    frontier = [(dist[start], next(tie), 0, start, None)]
    parent: dict[tuple[int, int], tuple[int, int] | None] = {}
    while frontier:
        _, _, t, s, prev = heapq.heappop(frontier)
        if (s, t) in parent:
            continue
        parent[(s, t)] = prev
        if s == goal:  # the delivery holds any number: done for good
            path = []
            node: tuple[int, int] | None = (s, t)
            while node is not None:
                path.append(node[0])
                node = parent[node]
            return path[::-1]
        if t >= horizon:
            continue
        for nxt in [s, *g.delta[s].values()]:
            if (rm.cells[nxt], t + 1) in constraints or (nxt, t + 1) in parent:
                continue
            heapq.heappush(frontier, (t + 1 + dist[nxt], next(tie), t + 1, nxt, (s, t)))
    return None


def _at(path: Sequence[int], t: int) -> int:
    return path[t] if t < len(path) else path[-1]


def _first_conflict(models, paths, exempt):
    """(robot i, cell, t, robot j, cell, t') to branch on, or None."""
    horizon = max(len(p) for p in paths)
    for t in range(horizon):
        where: dict[int, int] = {}
        for i, p in enumerate(paths):
            c = models[i].cells[_at(p, t)]
            if c in exempt:
                continue
            if c in where:
                return (where[c], c, t, i, c, t)
            where[c] = i
        if t == 0:
            continue
        for i, p in enumerate(paths):
            c = models[i].cells[_at(p, t)]
            if c in exempt or models[i].cells[_at(p, t - 1)] == c:
                continue
            for j, q in enumerate(paths):
                if j != i and models[j].cells[_at(q, t - 1)] == c:
                    return (i, c, t, j, c, t - 1)  # i enters c as j leaves it
    return None


def cbs(models: Sequence, exempt: frozenset[int], node_limit: int = 20000):
    """A sum-of-costs optimal plan: (paths as state lists, makespan, nodes), or None."""
    from lookahead_dsl.online.policy import moves_to_marker

    dists = [moves_to_marker(m.automaton.delta, m.automaton.marked) for m in models]
    horizon = sum(d[m.automaton.initial] for d, m in zip(dists, models)) + len(models) * 4
    cons: list[set[tuple[int, int]]] = [set() for _ in models]
    paths = [_low_level(m, c, horizon, d) for m, c, d in zip(models, cons, dists)]
    if any(p is None for p in paths):
        return None
    tie = count()
    open_ = [(sum(len(p) - 1 for p in paths), next(tie), cons, paths)]
    nodes = 0
    while open_ and nodes < node_limit:
        _, _, cons, paths = heapq.heappop(open_)
        nodes += 1
        conflict = _first_conflict(models, paths, exempt)
        if conflict is None:
            return paths, max(len(p) - 1 for p in paths), nodes
        i, ci, ti, j, cj, tj = conflict
        for agent, cell, t in ((i, ci, ti), (j, cj, tj)):
            new_cons = list(cons)
            new_cons[agent] = cons[agent] | {(cell, t)}
            p = _low_level(models[agent], new_cons[agent], horizon, dists[agent])
            if p is None:
                continue
            new_paths = list(paths)
            new_paths[agent] = p
            heapq.heappush(open_, (sum(len(x) - 1 for x in new_paths), next(tie), new_cons, new_paths))
    return None
