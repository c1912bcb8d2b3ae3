"""State minimisation (TCT ``minstate``): the smallest automaton with the
same closed and marked languages.

Two states are equivalent when the same strings lead from each to a defined
state and the same ones to a marker state.  Only the reachable part is
kept, states that cannot reach a marker state stay (they carry the closed
language).  The coarsest such partition is computed with Hopcroft's
algorithm on a refinable partition, O(m log n) for m transitions: blocks
start as the classes of (marked, enabled events), which a missing transition
never splits again, so no dump state is needed.

>>> from .automaton import Automaton, Event
>>> g = Automaton.build("G", [Event(11, True)], 3, [(0, 11, 1), (1, 11, 2), (2, 11, 2)], marked=[1, 2])
>>> m = minstate(g)
>>> m.num_states, list(m.transitions()), sorted(m.marked)
(2, [(0, 11, 1), (1, 11, 1)], [1])
"""

from __future__ import annotations

from .automaton import Automaton
from .structure import reachable, subautomaton


def minstate(g: Automaton, name: str | None = None) -> Automaton:
    """TCT ``minstate``: the minimal automaton of the reachable part of
    ``g``; states numbered breadth-first from the initial state, events in
    label order; the alphabet is kept, state labels are dropped (a state
    stands for several)."""
    name = g.name if name is None else name
    if g.is_empty():
        return Automaton.empty(name, g.events)
    seen = reachable(g)
    if len(seen) < g.num_states:
        g = subautomaton(g, seen)
    return quotient(g, coarsest_partition(g), name)


def coarsest_partition(g: Automaton) -> list[int]:
    """The block of each state in the coarsest partition that respects
    marking and transitions (states of one block are equivalent)."""
    partition = _Partition(g)
    preds: list[list[tuple[int, int]]] = [[] for _ in range(g.num_states)]
    for s, row in enumerate(g.delta):
        for label, t in row.items():
            preds[t].append((label, s))
    work = list(range(len(partition.first)))  # Hopcroft: every block, then the smaller half of each split
    while work:
        b = work.pop()
        by_event: dict[int, list[int]] = {}
        for t in partition.members(b):
            for label, s in preds[t]:
                by_event.setdefault(label, []).append(s)
        for sources in by_event.values():
            work += partition.split_by(sources)
    return partition.block


def quotient(g: Automaton, block: list[int], name: str) -> Automaton:
    """``g`` with each block of states made one state, numbered breadth-first
    from the initial state's block (events in label order)."""
    assert g.initial is not None
    rep: dict[int, int] = {}
    for s in range(g.num_states):
        rep.setdefault(block[s], s)
    number = {block[g.initial]: 0}
    order = [block[g.initial]]
    delta: list[dict[int, int]] = []
    for b in order:  # grows while we walk it
        row = {}
        for label, t in sorted(g.delta[rep[b]].items()):
            j = number.get(block[t])
            if j is None:
                j = number[block[t]] = len(order)
                order.append(block[t])
            row[label] = j
        delta.append(row)
    marked = [i for i, b in enumerate(order) if rep[b] in g.marked]
    return Automaton(name, g.events, delta, 0, marked)


class _Partition:
    """A refinable partition of ``0 .. n-1``: each block is a slice
    ``elems[first[b]:end[b]]``; marked elements of a block are moved to its
    front, ``elems[first[b]:mid[b]]``, until the block is split."""

    def __init__(self, g: Automaton):
        classes: dict[tuple, list[int]] = {}
        for s, row in enumerate(g.delta):
            classes.setdefault((s in g.marked, tuple(sorted(row))), []).append(s)
        self.elems: list[int] = []
        self.first: list[int] = []
        self.end: list[int] = []
        self.block = [0] * g.num_states
        for b, members in enumerate(classes.values()):
            self.first.append(len(self.elems))
            for s in members:
                self.block[s] = b
            self.elems += members
            self.end.append(len(self.elems))
        self.mid = list(self.first)
        self.loc = [0] * g.num_states
        for i, s in enumerate(self.elems):
            self.loc[s] = i

    def members(self, b: int) -> list[int]:
        return self.elems[self.first[b] : self.end[b]]

    def split_by(self, sources: list[int]) -> list[int]:
        """Split every block into its members in ``sources`` and the rest;
        returns the new blocks (each the smaller part of its old block)."""
        elems, loc, mid, block = self.elems, self.loc, self.mid, self.block
        touched = []
        for s in sources:
            b = block[s]
            i, j = loc[s], mid[b]
            if i < j:
                continue  # marked already
            if j == self.first[b]:
                touched.append(b)
            other = elems[j]
            elems[i], elems[j] = other, s
            loc[other], loc[s] = i, j
            mid[b] = j + 1
        return [new for new in map(self._split, touched) if new is not None]

    def _split(self, b: int) -> int | None:
        first, mid, end = self.first[b], self.mid[b], self.end[b]
        self.mid[b] = first
        if mid == end:
            return None
        new = len(self.first)
        if mid - first <= end - mid:  # the marked part is the new block
            lo, hi = first, mid
            self.first[b] = self.mid[b] = mid
        else:
            lo, hi = mid, end
            self.end[b] = mid
        self.first.append(lo)
        self.end.append(hi)
        self.mid.append(lo)
        for i in range(lo, hi):
            self.block[self.elems[i]] = new
        return new
