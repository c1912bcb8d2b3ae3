"""Supervisor synthesis (TCT ``supcon``) and control data (TCT ``condat``).

``supcon(G, E)`` works on the meet of plant and specification: an event
occurs only when both enable it, so a specification event the plant never
uses simply never occurs, and a plant event the specification lacks is
disabled by it (TCT's convention: selfloop the specification to leave an
event free).  A product state is *bad* when the plant enables an
uncontrollable event there that the specification does not.  The
supremal controllable nonblocking sublanguage is the greatest fixpoint of
"remove bad states, states with an uncontrollable transition into a removed
state, and states that cannot reach a marker state"; it is computed
backwards with predecessor lists and work lists, then trimmed to the part
reachable from the initial state.

>>> from .automaton import Automaton, Event
>>> ev = [Event(1, True), Event(2, False)]
>>> plant = Automaton.build("G", ev, 3, [(0, 1, 1), (1, 2, 2), (0, 2, 0)], marked=[0, 2])
>>> spec = Automaton.build("E", ev, 2, [(0, 1, 1), (0, 2, 0)], marked=[0, 1])
>>> s = supcon(plant, spec)
>>> s.num_states, s.num_transitions, condat(plant, s)
(1, 1, {0: [1]})
"""

from __future__ import annotations

from typing import Iterable, Mapping

from .automaton import Automaton, Event
from .product import PROGRESS_EVERY, BudgetExceeded, Progress


def supcon(
    plant: Automaton, spec: Automaton, name: str = "", budget: int | None = None, progress: Progress | None = None
) -> Automaton:
    """TCT ``supcon``: the trim supervisor of the supremal controllable
    nonblocking sublanguage of L_m(spec) ∩ L_m(plant) w.r.t. ``plant``.

    Controllability is the plant's.  ``state_labels`` are
    ``(plant label, spec label)`` pairs; the alphabet is the union of both.
    ``progress`` hears of the states found while the meet is explored
    ("explore"), then once as the fixpoint starts ("prune") and once as the
    result is extracted ("trim").
    """
    events = _supervisor_events(plant, spec)
    if plant.is_empty() or spec.is_empty():
        return Automaton.empty(name, events)
    report = progress or _silent
    codes, succ, bad, upred, pred = _meet_graph(plant, spec, budget, report)
    ny = spec.num_states
    marked = [i for i, c in enumerate(codes) if c // ny in plant.marked and c % ny in spec.marked]
    report("prune", len(codes))
    _fixpoint(bad, upred, pred, marked)
    report("trim", len(codes))
    return _extract(plant, spec, codes, succ, bad, events, name)


def _silent(phase: str, states: int) -> None:
    """The progress of a caller that does not ask for it."""


def missing_events(plant: Automaton, spec: Automaton) -> list[int]:
    """The plant's events the spec's alphabet lacks, sorted: ``supcon``
    disables them (TCT's convention), which is seldom what was meant."""
    return sorted(set(plant.events) - set(spec.events))


def _supervisor_events(plant: Automaton, spec: Automaton) -> dict[int, Event]:
    """The union of both alphabets, sorted: the plant decides controllability,
    and an event keeps the name either of them gives it."""
    events: dict[int, Event] = {}
    for label in sorted(set(plant.events) | set(spec.events)):
        ev = plant.events.get(label) or spec.events[label]
        other = spec.events.get(label)
        if ev.name is None and other is not None and other.name is not None:
            ev = Event(label, ev.controllable, other.name)
        events[label] = ev
    return events


def _meet_graph(
    plant: Automaton, spec: Automaton, budget: int | None, progress: Progress = _silent
) -> tuple[list[int], list[dict[int, int]], bytearray, list[list[int]], list[list[int]]]:
    """Reachable meet of plant and spec as flat lists: ``codes[i]`` = x*ny+y,
    ``succ[i]`` = {label: j}, ``bad`` flags, predecessor lists (``upred``
    over uncontrollable transitions only, ``pred`` over all)."""
    assert plant.initial is not None and spec.initial is not None
    ny = spec.num_states
    unc = plant.uncontrollable
    prows = [sorted(d.items()) if len(d) > 1 else d.items() for d in plant.delta]
    sdelta = spec.delta
    code0 = plant.initial * ny + spec.initial
    index = {code0: 0}
    codes = [code0]
    succ: list[dict[int, int]] = []
    bad = bytearray()
    upred: list[list[int]] = [[]]
    pred: list[list[int]] = [[]]
    limit = -1 if budget is None else budget
    for i, code in enumerate(codes):
        if not i % PROGRESS_EVERY:
            progress("explore", len(codes))
        x, y = divmod(code, ny)
        srow = sdelta[y]
        out = {}
        is_bad = 0
        for e, x2 in prows[x]:
            y2 = srow.get(e)
            if y2 is None:
                if e in unc:
                    is_bad = 1
                continue
            c2 = x2 * ny + y2
            j = index.get(c2)
            if j is None:
                j = index[c2] = len(codes)
                if j == limit:
                    raise BudgetExceeded(limit, "supervisor product")
                codes.append(c2)
                upred.append([])
                pred.append([])
            out[e] = j
            pred[j].append(i)
            if e in unc:
                upred[j].append(i)
        succ.append(out)
        bad.append(is_bad)
    return codes, succ, bad, upred, pred


def _fixpoint(bad: bytearray, upred: list[list[int]], pred: list[list[int]], marked: list[int]) -> None:
    """Grow ``bad`` in place to the complement of the supremal controllable
    nonblocking state set."""
    work = [i for i, b in enumerate(bad) if b]
    while True:
        while work:  # uncontrollable predecessors of bad states are bad
            j = work.pop()
            for i in upred[j]:
                if not bad[i]:
                    bad[i] = 1
                    work.append(i)
        live = bytearray(len(bad))  # coreachable through good states
        stack = [m for m in marked if not bad[m]]
        for m in stack:
            live[m] = 1
        while stack:
            for i in pred[stack.pop()]:
                if not live[i] and not bad[i]:
                    live[i] = 1
                    stack.append(i)
        work = [i for i, b in enumerate(bad) if not b and not live[i]]
        if not work:
            return
        for i in work:
            bad[i] = 1


def _extract(
    plant: Automaton,
    spec: Automaton,
    codes: list[int],
    succ: list[dict[int, int]],
    bad: bytearray,
    events: Mapping[int, Event],
    name: str,
) -> Automaton:
    if bad[0]:
        return Automaton.empty(name, events)
    seen = bytearray(len(bad))  # good states reachable through good states
    seen[0] = 1
    stack = [0]
    while stack:
        for j in succ[stack.pop()].values():
            if not bad[j] and not seen[j]:
                seen[j] = 1
                stack.append(j)
    order = [i for i, s in enumerate(seen) if s]  # discovery order, as TCT
    new = {i: k for k, i in enumerate(order)}
    delta = []
    for i in order:
        row = succ[i]
        delta.append({e: new[j] for e, j in row.items() if not bad[j]})
    ny = spec.num_states
    marked = [k for k, i in enumerate(order) if codes[i] // ny in plant.marked and codes[i] % ny in spec.marked]
    plabels = plant.state_labels or range(plant.num_states)
    slabels = spec.state_labels or range(spec.num_states)
    labels = [(plabels[codes[i] // ny], slabels[codes[i] % ny]) for i in order]
    return Automaton(name, events, delta, 0, marked, labels)


def _pairs(plant: Automaton, sup: Automaton) -> list[tuple[int, int]]:
    """Reachable state pairs of meet(plant, sup), breadth-first."""
    if plant.initial is None or sup.initial is None:
        return []
    start = (plant.initial, sup.initial)
    seen = {start}
    order = [start]
    for x, y in order:
        srow = sup.delta[y]
        for e, x2 in plant.delta[x].items():
            y2 = srow.get(e)
            if y2 is not None and (x2, y2) not in seen:
                seen.add((x2, y2))
                order.append((x2, y2))
    return order


def condat(plant: Automaton, sup: Automaton) -> dict[int, list[int]]:
    """TCT ``condat``: for each state of ``sup``, the sorted controllable
    labels that the plant enables and ``sup`` disables there (over the
    reachable meet of the two).  States with nothing to disable are left out.
    """
    return _disabled(plant, sup, plant.controllable)


def uncontrollable_disablements(plant: Automaton, sup: Automaton) -> dict[int, list[int]]:
    """Like :func:`condat` for uncontrollable events: where ``sup`` disables
    an uncontrollable event the plant enables (empty iff controllable)."""
    return _disabled(plant, sup, plant.uncontrollable)


def _disabled(plant: Automaton, sup: Automaton, events: Iterable[int]) -> dict[int, list[int]]:
    """Per state of ``sup`` (reachable in the meet), the sorted labels of
    ``events`` that the plant enables there and ``sup`` does not."""
    found: dict[int, set[int]] = {}
    for x, y in _pairs(plant, sup):
        srow = sup.delta[y]
        off = {e for e in plant.delta[x] if e in events and e not in srow}
        if off:
            found.setdefault(y, set()).update(off)
    return {y: sorted(found[y]) for y in sorted(found)}


def is_controllable(plant: Automaton, sup: Automaton) -> bool:
    """Whether L(sup) is controllable w.r.t. the plant: no reachable state of
    meet(plant, sup) has a plant-enabled uncontrollable event that ``sup``
    disables."""
    return not uncontrollable_disablements(plant, sup)
