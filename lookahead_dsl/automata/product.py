"""Products: TCT ``sync`` (shared events synchronise) and ``meet`` (all do).

Product states are explored breadth-first from the initial state and coded
as one mixed-radix integer, so a step is integer arithmetic and one dict
look-up; each result state's label is the tuple of its components' labels.

>>> from .automaton import Automaton, Event
>>> a = Automaton.build("A", [Event(11, True), Event(10, False)], 2,
...                     [(0, 11, 1), (1, 10, 0)], marked=[0])
>>> b = Automaton.build("B", [Event(21, True), Event(20, False)], 2,
...                     [(0, 21, 1), (1, 20, 0)], marked=[0])
>>> p = sync(a, b)
>>> p.num_states, p.num_transitions, p.state_labels[0]
(4, 8, (0, 0))
"""

from __future__ import annotations

from typing import Callable, Hashable, Iterable, Mapping, Sequence

from .automaton import Automaton, Event

# One automaton's transitions, and the moves of a product's component c:
# per state, (label, c, code step, target, partners) for the events c leads;
# partners are the other owners with their strides.
Delta = Sequence[Mapping[int, int]]
Partners = tuple[tuple[int, int], ...]
MoveTable = list[tuple[tuple[int, int, int, int, Partners], ...]]

# progress(phase, states): how far a long exploration has come, called every
# PROGRESS_EVERY states with the number of states found so far (phase
# "explore"; supcon also "prune" and "trim").  The kernel never prints.
Progress = Callable[[str, int], None]
PROGRESS_EVERY = 8192


class BudgetExceeded(Exception):
    """A product or supervisor would have more states than its budget."""

    def __init__(self, budget: int, what: str = "product"):
        self.budget = budget
        self.what = what
        super().__init__(f"{what} exceeds the budget of {budget:,} states")


def union_events(automata: Iterable[Automaton]) -> dict[int, Event]:
    """The union of the alphabets, sorted by label.

    Raises ``ValueError`` when one label is controllable in one automaton and
    uncontrollable in another.  A named event wins over an unnamed one.
    """
    merged: dict[int, Event] = {}
    for g in automata:
        for label, ev in g.events.items():
            old = merged.get(label)
            if old is None or (old.name is None and ev.name is not None):
                if old is not None and old.controllable != ev.controllable:
                    raise _clash(label, g)
                merged[label] = ev
            elif old.controllable != ev.controllable:
                raise _clash(label, g)
    return {label: merged[label] for label in sorted(merged)}


def _clash(label: int, g: Automaton) -> ValueError:
    return ValueError(f"event {label} is controllable in one automaton and not in {g.name or 'another'}")


def sync(
    *automata: Automaton, name: str = "", budget: int | None = None, progress: Progress | None = None
) -> Automaton:
    """Synchronous product (TCT ``sync``): shared events synchronise.

    Only the part reachable from the initial state is built.  The alphabet
    of the result is the union of the components' alphabets (``events``);
    ``state_labels[i]`` is the tuple of the components' ``label_of`` states.
    Raises :class:`BudgetExceeded` above ``budget`` states; ``progress``
    hears of the states found while it explores.
    """
    events = union_events(automata)
    owners = {label: [c for c, g in enumerate(automata) if label in g.events] for label in events}
    return _product(automata, owners, events, name, budget, progress)


def meet(
    *automata: Automaton, name: str = "", budget: int | None = None, progress: Progress | None = None
) -> Automaton:
    """TCT ``meet``: every event must be enabled in every component.

    The language is the intersection of the components' languages; the
    alphabet of the result is the union of theirs.
    """
    events = union_events(automata)
    everyone = list(range(len(automata)))
    owners = {label: everyone for label in events}
    return _product(automata, owners, events, name, budget, progress)


def product_size(*automata: Automaton, shared_only: bool = True, limit: int) -> int:
    """How many states ``sync`` (``shared_only``) or ``meet`` of ``automata``
    would have, counted without building them: only each state's integer code
    is kept, a few dozen bytes a state where the product keeps hundreds.
    Raises :class:`BudgetExceeded` as soon as the count passes ``limit``, so a
    caller can refuse a product before it takes the memory.
    """
    if not automata:
        raise ValueError("a product needs at least one automaton")
    if any(g.is_empty() for g in automata):
        return 0
    events = union_events(automata)
    everyone = list(range(len(automata)))
    owners = {
        label: [c for c, g in enumerate(automata) if label in g.events] if shared_only else everyone for label in events
    }
    strides = _strides(automata)
    moves = [_moves(g, c, owners, strides) for c, g in enumerate(automata)]
    deltas = [g.delta for g in automata]
    sizes = [g.num_states for g in automata]
    code0 = sum((g.initial or 0) * k for g, k in zip(automata, strides))  # none is empty
    seen, todo = {code0}, [code0]
    while todo:
        code = todo.pop()
        t = [code // k % n for k, n in zip(strides, sizes)]
        for c, s in enumerate(t):
            for label, _, step, _, partners in moves[c][s]:
                nxt = _next_code(deltas, t, code + step, label, partners)
                if nxt is not None and nxt not in seen:
                    seen.add(nxt)
                    if len(seen) > limit:
                        raise BudgetExceeded(limit)
                    todo.append(nxt)
    return len(seen)


def _product(
    automata: Sequence[Automaton],
    owners: Mapping[int, list[int]],
    events: dict[int, Event],
    name: str,
    budget: int | None,
    progress: Progress | None = None,
) -> Automaton:
    if not automata:
        raise ValueError("a product needs at least one automaton")
    if any(g.is_empty() for g in automata):
        return Automaton.empty(name, events)
    strides = _strides(automata)
    moves = [_moves(g, c, owners, strides) for c, g in enumerate(automata)]
    tuples, delta = _explore(automata, moves, strides, -1 if budget is None else budget, progress)
    marked: Sequence[int] = range(len(tuples))
    for c, g in enumerate(automata):  # filter component by component: marks are sparse
        m = g.marked
        marked = [i for i in marked if tuples[i][c] in m]
    labels: Sequence[Hashable]
    if all(g.state_labels is None for g in automata):
        labels = tuples
    else:
        tables = [[g.label_of(s) for s in range(g.num_states)] for g in automata]
        labels = [tuple([tab[s] for s, tab in zip(t, tables)]) for t in tuples]
    return Automaton(name, events, delta, 0, marked, labels)


def _explore(
    automata: Sequence[Automaton],
    moves: Sequence[MoveTable],
    strides: list[int],
    limit: int,
    progress: Progress | None = None,
) -> tuple[list[tuple[int, ...]], list[dict[int, int]]]:
    """Breadth-first exploration, events in label order at each state (TCT's
    numbering); returns the state tuples and the delta."""
    deltas = [g.delta for g in automata]
    ordered = _leaders_in_label_order(moves)
    start = tuple(g.initial for g in automata if g.initial is not None)
    assert len(start) == len(automata), "the caller leaves out empty automata"
    code0 = sum(s * k for s, k in zip(start, strides))
    index = {code0: 0}
    tuples = [start]
    codes = [code0]
    delta: list[dict[int, int]] = []
    for i, t in enumerate(tuples):  # grows while we walk it
        if progress is not None and not i % PROGRESS_EVERY:
            progress("explore", len(tuples))
        out: dict[int, int] = {}
        code = codes[i]
        row = [m for c, s in enumerate(t) for m in moves[c][s]]
        if not ordered:
            row.sort()  # labels are unique in a row: only labels are compared
        for label, c, step, dst, partners in row:
            nxt = code + step
            moved: list[tuple[int, int, int]] = []
            if partners:
                found = _partners(deltas, t, label, partners)
                if found is None:
                    continue
                moved = found
                for o, d, stride in moved:
                    nxt += (d - t[o]) * stride
            j = index.get(nxt)
            if j is None:
                j = index[nxt] = len(tuples)
                if j == limit:
                    raise BudgetExceeded(limit)
                nt = list(t)
                nt[c] = dst
                if partners:
                    for o, d, _ in moved:
                        nt[o] = d
                tuples.append(tuple(nt))
                codes.append(nxt)
            out[label] = j
        delta.append(out)
    if progress is not None:
        progress("explore", len(tuples))
    return tuples, delta


def _leaders_in_label_order(moves: Sequence[MoveTable]) -> bool:
    """Whether visiting components in order already visits labels in order
    (every label led by component c is below those led by c+1)."""
    last = -1
    for table in moves:
        labels = [m[0] for row in table for m in row]
        if labels:
            if min(labels) <= last:
                return False
            last = max(labels)
    return True


def _next_code(
    deltas: Sequence[Delta], t: Sequence[int], moved_alone: int, label: int, partners: Partners
) -> int | None:
    """The code after an event given the code when its leader alone moves
    (None when a partner blocks it)."""
    if not partners:
        return moved_alone
    moved = _partners(deltas, t, label, partners)
    return None if moved is None else moved_alone + sum((d - t[o]) * stride for o, d, stride in moved)


def _partners(
    deltas: Sequence[Delta], t: Sequence[int], label: int, partners: Partners
) -> list[tuple[int, int, int]] | None:
    """The partners' targets on a shared event, or None if one blocks it."""
    moved = []
    for o, stride in partners:
        d = deltas[o][t[o]].get(label)
        if d is None:
            return None
        moved.append((o, d, stride))
    return moved


def _strides(automata: Sequence[Automaton]) -> list[int]:
    strides, k = [], 1
    for g in reversed(automata):
        strides.append(k)
        k *= g.num_states
    return strides[::-1]


def _moves(g: Automaton, c: int, owners: Mapping[int, list[int]], strides: list[int]) -> MoveTable:
    """Per state of component ``c``: ``(label, c, code step, target, partners)`` for the
    events that ``c`` leads (it is their first owner); ``partners`` are the
    other owners with their strides, which must also enable the event."""
    table = []
    for s, d in enumerate(g.delta):
        row = []
        for label in sorted(d):
            own = owners[label]
            if own[0] != c:
                continue
            partners = tuple((o, strides[o]) for o in own[1:])
            row.append((label, c, (d[label] - s) * strides[c], d[label], partners))
        table.append(tuple(row))
    return table
