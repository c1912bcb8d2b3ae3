"""The pieces of a completion order's proof (:mod:`.order`): witnesses, edits, plans.

A *witness* is a path of one robot's model from its state to delivery,
linked both ways so that a detour can replace a stretch of it; an *edit*
is such a replacement, and a *plan* a tentative move with the edits and new
places in the order that keep the proof.  Also the static facts about a
robot's model the repairs use: a topological rank of its states and the
states every way to delivery passes (cuts).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

from ..automata import Automaton

Blocked = Callable[[int], bool]  # is this cell in the way?


class _Witness:
    """A path of one robot's model from its state (``head``) to delivery, linked both ways."""

    __slots__ = ("head", "nxt", "prv", "at")

    def __init__(self, path: Sequence[int], cells: Sequence[int], guarded: frozenset[int]) -> None:
        self.head = path[0]
        self.nxt: dict[int, int] = dict(zip(path, path[1:]))
        self.prv: dict[int, int] = dict(zip(path[1:], path))
        self.at: dict[int, list[int]] = {}  # guarded cell -> the witness's states there, after its head
        for s in path[1:]:
            c = cells[s]
            if c in guarded:
                self.at.setdefault(c, []).append(s)

    def states(self) -> list[int]:
        out = [self.head]
        while out[-1] in self.nxt:
            out.append(self.nxt[out[-1]])
        return out


@dataclass(frozen=True)
class _Edit:
    """A new stretch of a witness: from ``start`` (the old head, a state on it, or
    a new head) through ``states`` to ``join`` (a later state of the old witness,
    or None: ``states`` end at delivery)."""

    start: int
    states: tuple[int, ...]
    join: int | None
    head: bool = False  # ``start`` becomes the head
    full: bool = False  # ``start`` and ``states`` are the whole new witness


@dataclass
class _Plan:
    """A tentative move that keeps a completion order, and how to apply it."""

    robot: int
    state: int
    holds: int | None  # the cell the robot holds after the move
    edits: dict[int, _Edit] = field(default_factory=dict)
    keys: dict[int, float] = field(default_factory=dict)  # new places in the order


def _ranks(delta: Sequence[Mapping[int, int]]) -> Sequence[int] | range:
    """A topological rank of an acyclic model's states (moves go up in rank):
    the state numbers themselves when every move goes to a higher one."""
    n = len(delta)
    if all(t > s for s, d in enumerate(delta) for t in d.values()):
        return range(n)
    indeg = [0] * n
    for d in delta:
        for t in d.values():
            indeg[t] += 1
    todo = [s for s in range(n) if indeg[s] == 0]
    rank = [0] * n
    k = 0
    while todo:
        s = todo.pop()
        rank[s] = k
        k += 1
        for t in delta[s].values():
            indeg[t] -= 1
            if indeg[t] == 0:
                todo.append(t)
    return rank


def _cuts(g: Automaton) -> frozenset[int]:
    """States every way from the initial state to delivery passes: in a
    model whose moves all go one level deeper, the states alone at their level."""
    if g.initial is None:
        return frozenset()
    depth = {g.initial: 0}
    todo = [g.initial]
    for s in todo:
        for t in g.delta[s].values():
            if t not in depth:
                depth[t] = depth[s] + 1
                todo.append(t)
    count: dict[int, int] = {}
    for s, d in depth.items():
        for t in g.delta[s].values():
            if depth[t] != d + 1:
                return frozenset()
        count[d] = count.get(d, 0) + 1
    return frozenset(s for s, d in depth.items() if count[d] == 1)


def _successors(d: Mapping[int, int], preferred: int | None) -> list[int]:
    """Successors to try, the preferred one last (popped first)."""
    out = list(d.values())
    if preferred is not None and len(out) > 1:
        out.remove(preferred)
        out.append(preferred)
    return out
