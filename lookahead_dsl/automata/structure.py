"""Reachability, trimming and other structural operations.

>>> from .automaton import Automaton, Event
>>> g = Automaton.build("G", [Event(1, True)], 3, [(0, 1, 1), (2, 1, 0)], marked=[0])
>>> sorted(reachable(g)), sorted(coreachable(g)), trim(g).num_states
([0, 1], [0, 2], 1)
"""

from __future__ import annotations

from typing import Iterable, Mapping

from .automaton import Automaton, Event


def reachable(g: Automaton, start: Iterable[int] | None = None) -> set[int]:
    """States reachable from the initial state (or from ``start``)."""
    if start is None:
        start = () if g.initial is None else (g.initial,)
    seen = set(start)
    stack = list(seen)
    delta = g.delta
    while stack:
        for dst in delta[stack.pop()].values():
            if dst not in seen:
                seen.add(dst)
                stack.append(dst)
    return seen


def predecessors(g: Automaton) -> list[list[int]]:
    """For each state, the sources of its incoming transitions (with repeats)."""
    preds: list[list[int]] = [[] for _ in range(g.num_states)]
    for src, d in enumerate(g.delta):
        for dst in d.values():
            preds[dst].append(src)
    return preds


def coreachable(g: Automaton, targets: Iterable[int] | None = None) -> set[int]:
    """States from which a marker state (or one of ``targets``) is reachable."""
    seen = set(g.marked if targets is None else targets)
    stack = list(seen)
    preds = predecessors(g)
    while stack:
        for src in preds[stack.pop()]:
            if src not in seen:
                seen.add(src)
                stack.append(src)
    return seen


def subautomaton(g: Automaton, keep_states: Iterable[int], name: str | None = None) -> Automaton:
    """``g`` restricted to ``keep_states``, renumbered in increasing order.

    The alphabet is unchanged; each new state's label is the old state's
    ``label_of``.  Without the initial state the result is empty.
    """
    keep = sorted(set(keep_states))
    name = g.name if name is None else name
    if g.initial is None or g.initial not in set(keep):
        return Automaton.empty(name, g.events)
    new = {old: i for i, old in enumerate(keep)}
    delta = []
    for old in keep:
        delta.append({e: new[d] for e, d in g.delta[old].items() if d in new})
    marked = [new[m] for m in g.marked if m in new]
    labels = [g.label_of(old) for old in keep]
    return Automaton(name, g.events, delta, new[g.initial], marked, labels)


def trim(g: Automaton, name: str | None = None) -> Automaton:
    """TCT ``trim``: the states both reachable and coreachable."""
    return subautomaton(g, reachable(g) & coreachable(g), name)


def non_trim_states(g: Automaton) -> int:
    """How many states of ``g`` are unreachable or cannot reach a marker
    state (0: ``g`` is trim)."""
    return g.num_states - len(reachable(g) & coreachable(g))


def _event(label: int | Event, known: dict[int, Event]) -> Event:
    if isinstance(label, Event):
        return label
    return known.get(label) or Event.tct(label)


def selfloop(g: Automaton, events: Iterable[int | Event], name: str | None = None) -> Automaton:
    """TCT ``selfloop``: add a self-loop on each event at every state.

    Labels are taken from ``g``'s alphabet when known, else TCT's parity
    rule decides controllability.  A state that already has a transition on
    the event keeps it (the result stays deterministic).
    """
    added = [_event(e, g.events) for e in events]
    alphabet = dict(g.events)
    for ev in added:
        alphabet.setdefault(ev.label, ev)
    alphabet = {label: alphabet[label] for label in sorted(alphabet)}
    delta = []
    for s, d in enumerate(g.delta):
        row = dict(d)
        for ev in added:
            row.setdefault(ev.label, s)
        delta.append(row)
    name = g.name if name is None else name
    return Automaton(name, alphabet, delta, g.initial, g.marked, g.state_labels)


def allevents(g: Automaton, name: str = "ALL") -> Automaton:
    """TCT ``allevents``: one marked state with a self-loop on every event of ``g``."""
    alphabet = {label: g.events[label] for label in sorted(g.events)}
    return Automaton(name, alphabet, [{label: 0 for label in alphabet}], 0, [0])


def complement(g: Automaton, extra: Iterable[int | Event] = (), name: str | None = None) -> Automaton:
    """TCT ``complement``: an automaton whose marked language is the
    complement of L_m(g) over the alphabet of ``g`` plus ``extra`` (closed
    language: every string).

    The reachable part of ``g`` with the marking inverted, and a marked dump
    state (label ``"dump"``, numbered last) that takes every missing
    transition, added only when some transition is missing; as TCT, the
    result is not minimised (:func:`~.minimize.minstate` does that).
    """
    name = g.name if name is None else name
    alphabet = dict(g.events)
    for ev in extra:
        ev = _event(ev, alphabet)
        alphabet.setdefault(ev.label, ev)
    labels = sorted(alphabet)
    alphabet = {label: alphabet[label] for label in labels}
    if g.is_empty():
        return Automaton(name, alphabet, [{label: 0 for label in labels}], 0, [0], ["dump"])
    seen = reachable(g)
    sub = g if len(seen) == g.num_states else subautomaton(g, seen)
    dump = sub.num_states
    delta = [{label: row.get(label, dump) for label in labels} for row in sub.delta]
    marked = [s for s in range(dump) if s not in sub.marked]
    states = [sub.label_of(s) for s in range(dump)]
    if any(len(row) < len(labels) for row in sub.delta):
        delta.append({label: dump for label in labels})
        marked.append(dump)
        states.append("dump")
    return Automaton(name, alphabet, delta, sub.initial, marked, states)


def relabel(g: Automaton, mapping: Mapping[int, Event | int], name: str | None = None) -> Automaton:
    """Rename events: ``mapping`` sends old labels to new labels (or Events;
    a bare label keeps the old event's controllability and name).  Labels not
    in ``mapping`` stay.  Raises ``ValueError`` if two events would merge."""
    new_events: dict[int, Event] = {}
    new_label: dict[int, int] = {}
    for label, ev in g.events.items():
        target = mapping.get(label, label)
        if not isinstance(target, Event):
            target = Event(target, ev.controllable, ev.name)
        if target.label in new_events:
            raise ValueError(f"relabelling merges events into {target.label}")
        new_events[target.label] = target
        new_label[label] = target.label
    delta = [{new_label[e]: d for e, d in row.items()} for row in g.delta]
    events = {label: new_events[label] for label in sorted(new_events)}
    return Automaton(g.name if name is None else name, events, delta, g.initial, g.marked, g.state_labels)


MAX_TCT_LABEL = 9999


def parity_renumbering(g: Automaton) -> dict[int, int]:
    """Fresh labels for the events TCT cannot carry as they are: those whose
    controllability breaks TCT's parity rule (odd = controllable) and those
    outside its labels 0..9999.  ``{old label: new label}``, empty when all
    fit.  New labels have the right parity, are unused by ``g`` and are taken
    in increasing order above its largest label (sorted old labels first),
    or, when none is left up there, from the lowest free one; so the map is
    deterministic.  Apply it with :func:`relabel`.  ``ValueError`` when TCT's
    labels run out.

    >>> g = Automaton.build("G", [Event(10, True), Event(20001, True)], 1, [])
    >>> parity_renumbering(g)
    {10: 11, 20001: 13}
    """
    wrong = [
        label
        for label, ev in sorted(g.events.items())
        if (label % 2 == 1) != ev.controllable or not 0 <= label <= MAX_TCT_LABEL
    ]
    used = set(g.events)
    mapping: dict[int, int] = {}
    top = max((label for label in used if label <= MAX_TCT_LABEL), default=-1)
    for label in wrong:
        want = 1 if g.events[label].controllable else 0
        free = _free_label(used, want, top + 1)
        if free is None:
            free = _free_label(used, want, 0)
        if free is None:
            raise ValueError(f"no free TCT label of the right parity for event {label}")
        mapping[label] = free
        used.add(free)
    return mapping


def _free_label(used: set[int], parity: int, start: int) -> int | None:
    """The lowest label from ``start`` up to 9999 with ``parity`` not in ``used``."""
    first = start + (start % 2 != parity)
    return next((c for c in range(first, MAX_TCT_LABEL + 1, 2) if c not in used), None)
