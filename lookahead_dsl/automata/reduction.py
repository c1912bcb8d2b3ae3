"""Supervisor reduction (TCT ``supreduce``): a smaller supervisor with the
same control action on the plant.

For each state x of the supervisor S: E(x) the events S enables there,
D(x) the events it disables (the control data, :func:`~.synthesis.condat`),
M(x) whether x is marked and T(x) whether some plant string that reaches x
is marked in the plant.  Two states are *control consistent* when neither
enables an event the other disables and, if both have T, they agree on M.
States are merged greedily, in state order: state i tries every later
state j, and a merge is kept when it and every merge it forces (the
successors of merged states on a shared event must merge too, so that the
result stays deterministic) keep each class control consistent.  The
quotient by the resulting congruence is the reduced supervisor: in meet
with the plant it has the closed and marked languages of S (Su and Wonham's
reduction; this is the greedy variant, so its size is an upper bound, not
always the smallest).

>>> from .automaton import Automaton, Event
>>> ev = [Event(11, True), Event(10, False)]
>>> plant = Automaton.build("G", ev, 2, [(0, 11, 1), (1, 10, 0), (1, 11, 1)], marked=[0])
>>> sup = Automaton.build("S", ev, 2, [(0, 11, 1), (1, 10, 0)], marked=[0])
>>> supreduce(plant, sup).num_states
2
"""

from __future__ import annotations

from typing import Mapping, Sequence

from .automaton import Automaton
from .synthesis import _pairs, condat


def supreduce(
    plant: Automaton, sup: Automaton, control: Mapping[int, Sequence[int]] | None = None, name: str = ""
) -> Automaton:
    """TCT ``supreduce``: a reduced supervisor for ``sup`` w.r.t. ``plant``
    from the control data ``control`` (``condat(plant, sup)`` when not
    given); states numbered breadth-first, the alphabet is ``sup``'s."""
    if sup.is_empty():
        return Automaton.empty(name, sup.events)
    if control is None:
        control = condat(plant, sup)
    classes = _Classes(sup, control, _plant_marked(plant, sup))
    for i in range(sup.num_states):
        if classes.find(i) != i:
            continue
        for j in range(i + 1, sup.num_states):
            if classes.find(j) == j and classes.find(i) == i:
                classes.try_merge(i, j)
    return _quotient(sup, classes, name)


def _plant_marked(plant: Automaton, sup: Automaton) -> set[int]:
    """The supervisor states some plant-marked string reaches (T above)."""
    return {y for x, y in _pairs(plant, sup) if x in plant.marked}


class _Classes:
    """A union-find over the supervisor's states with, per class, the union
    of E and D, whether it holds a T-state that is marked / not marked, and
    its successor class on each event.  Merges are tried on an overlay and
    kept only when every forced merge is consistent."""

    def __init__(self, sup: Automaton, control: Mapping[int, Sequence[int]], reached: set[int]):
        n = sup.num_states
        self.parent = list(range(n))
        self.enabled = [frozenset(row) for row in sup.delta]
        self.disabled = [frozenset(control.get(s, ())) for s in range(n)]
        self.marks = [(s in reached and s in sup.marked, s in reached and s not in sup.marked) for s in range(n)]
        self.succ: list[dict[int, int]] = [dict(row) for row in sup.delta]

    def find(self, s: int, overlay: dict | None = None) -> int:
        while True:
            up = overlay.get(s, self.parent[s]) if overlay is not None else self.parent[s]
            if up == s:
                return s
            s = up

    def try_merge(self, a: int, b: int) -> bool:
        overlay: dict[int, int] = {}
        summary: dict[int, tuple] = {}
        pending = [(a, b)]
        while pending:
            x, y = pending.pop()
            x, y = self.find(x, overlay), self.find(y, overlay)
            if x == y:
                continue
            ex, dx, mx, sx = summary.get(x) or self._summary(x)
            ey, dy, my, sy = summary.get(y) or self._summary(y)
            if ex & dy or ey & dx or (mx[0] and my[1]) or (mx[1] and my[0]):
                return False
            low, high = min(x, y), max(x, y)
            overlay[high] = low
            pending += [(sx[e], sy[e]) for e in sx.keys() & sy.keys()]
            summary[low] = (ex | ey, dx | dy, (mx[0] or my[0], mx[1] or my[1]), {**sy, **sx})
        self._commit(overlay, summary)
        return True

    def _summary(self, c: int) -> tuple:
        return self.enabled[c], self.disabled[c], self.marks[c], self.succ[c]

    def _commit(self, overlay: dict[int, int], summary: dict[int, tuple]) -> None:
        for high, low in overlay.items():
            self.parent[high] = low
        for c, (e, d, m, s) in summary.items():
            if self.find(c) == c:
                self.enabled[c], self.disabled[c], self.marks[c], self.succ[c] = e, d, m, s


def _quotient(sup: Automaton, classes: _Classes, name: str) -> Automaton:
    """One state per class, numbered breadth-first from the initial state's
    class, events in label order; a class is marked when it holds a marked
    state."""
    assert sup.initial is not None
    rows: dict[int, dict[int, int]] = {}
    marked_classes = {classes.find(s) for s in sup.marked}
    for s, row in enumerate(sup.delta):
        merged = rows.setdefault(classes.find(s), {})
        for label, t in row.items():
            merged[label] = classes.find(t)
    start = classes.find(sup.initial)
    number = {start: 0}
    order = [start]
    delta = []
    for c in order:  # grows while we walk it
        out = {}
        for label in sorted(rows[c]):
            target = rows[c][label]
            if target not in number:
                number[target] = len(order)
                order.append(target)
            out[label] = number[target]
        delta.append(out)
    return Automaton(name, sup.events, delta, 0, [number[c] for c in order if c in marked_classes])
