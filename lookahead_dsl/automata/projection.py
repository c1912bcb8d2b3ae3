"""Natural projection (TCT ``project``): erase the null events.

``project(g, null)`` recognises P(L(g)) and P(L_m(g)), where P erases the
events of ``null``: the subset construction over the other events, each
subset closed under null transitions (a subset is marked when it holds a
marker state), then :func:`minstate`.  The result is deterministic and
minimal, over the alphabet of ``g`` without ``null``.

>>> from .automaton import Automaton, Event
>>> g = Automaton.build("G", [Event.tct(l) for l in (10, 11, 13)], 3,
...                     [(0, 11, 1), (1, 13, 1), (1, 10, 2)], marked=[2])
>>> p = project(g, [13])
>>> sorted(p.events), list(p.transitions()), sorted(p.marked)
([10, 11], [(0, 11, 1), (1, 10, 2)], [2])
"""

from __future__ import annotations

from typing import Iterable

from .automaton import Automaton
from .minimize import minstate
from .product import BudgetExceeded


def project(g: Automaton, null: Iterable[int], name: str | None = None, budget: int | None = None) -> Automaton:
    """TCT ``project``: the minimal automaton of the natural projection that
    erases ``null`` (labels not in ``g``'s alphabet are ignored).  Raises
    :class:`BudgetExceeded` when the subset construction passes ``budget``
    subsets."""
    name = g.name if name is None else name
    erased = set(null)
    events = {label: ev for label, ev in g.events.items() if label not in erased}
    if g.is_empty():
        return Automaton.empty(name, events)
    return minstate(observer_automaton(g, erased, events, budget), name)


def observer_automaton(g: Automaton, erased: set[int], events: dict, budget: int | None = None) -> Automaton:
    """The subset construction of the projection (deterministic, not yet
    minimal): subsets numbered breadth-first, events in label order."""
    assert g.initial is not None
    closure = _NullClosure(g, erased)
    subsets, delta = _subsets(g, erased, closure, [closure.of((g.initial,))], budget)
    marked = [i for i, subset in enumerate(subsets) if not g.marked.isdisjoint(subset)]
    return Automaton(g.name, events, delta, 0, marked)


def _subsets(
    g: Automaton, erased: set[int], closure: _NullClosure, starts: list[frozenset[int]], budget: int | None = None
) -> tuple[list[frozenset[int]], list[dict[int, int]]]:
    """The subsets reachable from ``starts`` (numbered first, in order) by
    the events not erased, breadth-first, and their transitions."""
    index: dict[frozenset[int], int] = {}
    subsets: list[frozenset[int]] = []
    for start in starts:
        if start not in index:
            index[start] = len(subsets)
            subsets.append(start)
    delta: list[dict[int, int]] = []
    for subset in subsets:  # grows while we walk it
        moves: dict[int, set[int]] = {}
        for s in subset:
            for label, t in g.delta[s].items():
                if label not in erased:
                    moves.setdefault(label, set()).add(t)
        row = {}
        for label in sorted(moves):
            target = closure.of(moves[label])
            j = index.get(target)
            if j is None:
                j = index[target] = len(subsets)
                if j == budget:
                    raise BudgetExceeded(budget, "projection")
                subsets.append(target)
            row[label] = j
        delta.append(row)
    return subsets, delta


class _NullClosure:
    """The states reachable by null events, per state (memoised)."""

    def __init__(self, g: Automaton, erased: set[int]):
        self.null_rows = [[t for label, t in row.items() if label in erased] for row in g.delta]
        self.memo: dict[int, frozenset[int]] = {}

    def of(self, states: Iterable[int]) -> frozenset[int]:
        out: set[int] = set()
        for s in states:
            if s not in out:
                out |= self.one(s)
        return frozenset(out)

    def one(self, s: int) -> frozenset[int]:
        found = self.memo.get(s)
        if found is None:
            seen = {s}
            stack = [s]
            while stack:
                for t in self.null_rows[stack.pop()]:
                    if t not in seen:
                        seen.add(t)
                        stack.append(t)
            found = self.memo[s] = frozenset(seen)
        return found
