"""The paper's N-step truncation f^N(G, q).

Q^N are the states reachable from q by strings of length at most N;
Sigma^N the events with a transition from Q^N into Q^N; delta^N every
transition of G between states of Q^N (back edges and loops included);
q0^N = q; Q_m^N = Q_m ∩ Q^N (possibly empty).

>>> from .automaton import Automaton, Event
>>> g = Automaton.build("G", [Event(1, True), Event(3, True)], 4,
...                     [(0, 1, 1), (1, 1, 2), (2, 3, 3)], marked=[3])
>>> t = truncate(g, 0, 2)
>>> t.automaton.num_states, sorted(t.automaton.events), t.original, sorted(t.frontier)
(3, [1], (0, 1, 2), [2])
"""

from __future__ import annotations

from typing import NamedTuple

from .automaton import Automaton


class Truncation(NamedTuple):
    """The result of :func:`truncate`.

    - ``automaton``: f^N(G, q), renumbered breadth-first (initial state 0 =
      q), with the original states' labels;
    - ``original``: new state -> original state;
    - ``depth``: new state -> breadth-first distance from q (0 .. N);
    - ``frontier``: new states at distance exactly N;
    - ``exact``: new states reachable from q inside the truncation by some
      string of length exactly N (the paper's ``|s| = N``; contains the
      frontier, and with cycles also nearer states).
    """

    automaton: Automaton
    original: tuple[int, ...]
    depth: tuple[int, ...]
    frontier: frozenset[int]
    exact: frozenset[int]


def truncate(g: Automaton, q: int, n: int, name: str | None = None) -> Truncation:
    """f^n(g, q) as the paper defines it (``n >= 0``), with its bookkeeping."""
    if n < 0:
        raise ValueError(f"truncation depth must be >= 0, got {n}")
    if not 0 <= q < g.num_states:
        raise ValueError(f"state {q} is not a state of {g.name or 'the automaton'}")
    order, depth = _bfs(g, q, n)
    new = {old: i for i, old in enumerate(order)}
    delta = [{e: new[d] for e, d in sorted(g.delta[old].items()) if d in new} for old in order]
    used = sorted({e for row in delta for e in row})
    events = {e: g.events[e] for e in used}
    marked = [new[m] for m in order if m in g.marked]
    labels = [g.label_of(old) for old in order]
    auto = Automaton(g.name if name is None else name, events, delta, 0, marked, labels)
    frontier = frozenset(i for i, d in enumerate(depth) if d == n)
    return Truncation(auto, tuple(order), tuple(depth), frontier, _exact(delta, n))


def _bfs(g: Automaton, q: int, n: int) -> tuple[list[int], list[int]]:
    order, depth = [q], [0]
    seen = {q}
    head = 0
    while head < len(order):
        s, d = order[head], depth[head]
        head += 1
        if d == n:
            continue
        row = g.delta[s]
        for e in sorted(row):
            t = row[e]
            if t not in seen:
                seen.add(t)
                order.append(t)
                depth.append(d + 1)
    return order, depth


def _exact(delta: list[dict[int, int]], n: int) -> frozenset[int]:
    layer = {0}
    for _ in range(n):
        layer = {t for s in layer for t in delta[s].values()}
    return frozenset(layer)
