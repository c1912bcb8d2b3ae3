"""Natural observers (TCT ``natobs``): when the projection onto an image
alphabet keeps enough to complete marked strings, and how to widen it.

P (onto the image events) is an L_m(G)-observer when every string s of G
and every image string t with P(s)t in P(L_m(G)) have some u with su in
L_m(G) and P(su) = P(s)t.  In the projection's subset construction that
reads: every state x of a subset S has the same projected marked future
as S itself, P(L_m(G, x)) = P(L_m(G, S)).  :func:`observer_violation`
finds the first subset and state where it fails, by one subset
construction from every S and every x, reduced to marked-future classes.

:func:`natobs` widens the image until P is an observer: while some (S, x)
fails, it adds the lowest-numbered erased event on a transition from S
into x (else out of S)
(with every event observable P is the identity, so it ends); the image is
an observer's, not always the smallest one.

>>> from .automaton import Automaton, Event
>>> g = Automaton.build("G", [Event.tct(l) for l in (10, 11, 12, 13, 14)], 4,
...                     [(0, 11, 1), (1, 12, 2), (1, 13, 3), (3, 14, 0), (2, 10, 0)], marked=[0])
>>> observer_violation(g, [10]) is not None, natobs(g, [10])[1]
(True, [10, 12])
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

from .automaton import Automaton
from .minimize import coarsest_partition
from .projection import _NullClosure, _subsets, project
from .structure import coreachable


def observer_violation(g: Automaton, image: Iterable[int]) -> tuple[frozenset[int], int] | None:
    """A subset S of the projection onto ``image`` and a state x in it
    whose projected marked future differs from S's, or None when the
    projection is an L_m(g)-observer."""
    if g.is_empty():
        return None
    assert g.initial is not None
    erased = set(g.events) - set(image)
    closure = _NullClosure(g, erased)
    reached, _ = _subsets(g, erased, closure, [closure.of((g.initial,))])
    starts = reached + [closure.one(x) for subset in reached for x in sorted(subset)]
    subsets, delta = _subsets(g, erased, closure, starts)
    future = _marked_future_classes(g, subsets, delta)
    number = {subset: i for i, subset in enumerate(subsets)}
    for subset in reached:
        for x in sorted(subset):
            if future[number[closure.one(x)]] != future[number[subset]]:
                return subset, x
    return None


def _marked_future_classes(
    g: Automaton, subsets: Sequence[frozenset[int]], delta: Sequence[Mapping[int, int]]
) -> list[int]:
    """Per subset, a class number shared exactly by the subsets with the
    same marked future (-1: none at all)."""
    marked = [i for i, subset in enumerate(subsets) if not g.marked.isdisjoint(subset)]
    live = coreachable(Automaton("", g.events, delta, 0, marked))
    rows = [{e: t for e, t in row.items() if t in live} if i in live else {} for i, row in enumerate(delta)]
    block = coarsest_partition(Automaton("", g.events, rows, 0, marked))
    return [block[i] if i in live else -1 for i in range(len(subsets))]


def natobs(g: Automaton, image: Iterable[int], name: str = "") -> tuple[Automaton, list[int]]:
    """TCT ``natobs``: ``(projection onto the widened image, the widened
    image)``; the projection is minimal (:func:`~.projection.project`)."""
    seen = set(image) & set(g.events)
    while True:
        found = observer_violation(g, seen)
        if found is None:
            break
        seen.add(_widening_event(g, seen, *found))
    return project(g, set(g.events) - seen, name), sorted(seen)


def _widening_event(g: Automaton, seen: set[int], subset: frozenset[int], x: int) -> int:
    """The event to observe next: the lowest erased one that leads into
    ``x`` from its subset (what hides x among the others), else the lowest
    erased one out of the subset, else the lowest erased one."""
    into = [e for s in subset for e, t in g.delta[s].items() if t == x and e not in seen]
    if into:
        return min(into)
    leaving = [e for s in subset for e in g.delta[s] if e not in seen]
    return min(leaving) if leaving else min(set(g.events) - seen)
