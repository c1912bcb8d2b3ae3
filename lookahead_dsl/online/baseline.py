"""Generic reference steps built from the automata kernel, and Chung et al.'s baseline.

:func:`reference_step` computes one online decision the slow, obvious way:
``truncate`` each robot, ``sync`` the truncations (or truncate their product
again for ``horizon``), mark the pending states, cut the clashing states out
as the spec K(q) and call the kernel's ``supcon``.  Tests compare it with the
specialised product and fixpoint of :mod:`.product` and :mod:`.synthesis`.

:class:`ChungBaseline` is the original scheme (Chung, Lafortune and Lin 1992)
that the paper improves on: build the full plant G1 || ... || Gn once, then at
each state truncate the full product, f^N(G, q).  That is the ``horizon``
reading computed from the whole plant, so it is exact but needs the full
product in memory.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Hashable, Iterable, Sequence

from ..automata import Automaton, subautomaton, supcon, sync, truncate
from .conflicts import MutexTable
from .robot import RobotAutomaton


@dataclass(frozen=True)
class ReferenceStep:
    """One decision from the kernel: |SUP(q)|, gamma(q), |G(q)|, and the automata."""

    supervisor_states: int
    enabled: tuple[int, ...]
    plant_states: int
    plant: Automaton | None = field(default=None, compare=False, repr=False)
    supervisor: Automaton | None = field(default=None, compare=False, repr=False)
    spec: Automaton | None = field(default=None, compare=False, repr=False)


def _marked_copy(g: Automaton, marked: Iterable[int]) -> Automaton:
    return Automaton(g.name, g.events, g.delta, g.initial, marked, g.state_labels)


def _clashes(cells: Sequence[int], ids: Sequence[int], mutex: MutexTable, obstacles: frozenset[int]) -> bool:
    return any(c in obstacles for c in cells) or not mutex.respects(zip(ids, cells))


def _control(plant: Automaton, keep: list[int], unc: set[int]) -> ReferenceStep:
    """supcon(plant, K) with K = plant restricted to ``keep``, every state marked;
    ``unc``: the uncontrollable events the real plant allows at q."""
    events = plant.events
    spec = None
    if not keep or keep[0] != plant.initial:
        sup = Automaton.empty("SUP", events)
    else:
        spec = subautomaton(plant, keep, name="K")
        spec = _marked_copy(spec, range(spec.num_states))
        sup = supcon(plant, spec, name="SUP")
    enabled = set(unc)
    if not sup.is_empty():
        enabled |= {lab for lab in sup.delta[sup.initial or 0] if events[lab].controllable}
    return ReferenceStep(sup.num_states, tuple(sorted(enabled)), plant.num_states, plant, sup, spec)


def reference_step(
    robot_models: Sequence[RobotAutomaton],
    state: Sequence[int],
    n: int,
    reading: str,
    attitude: str,
    mutex: MutexTable,
    obstacles: frozenset[int] = frozenset(),
) -> ReferenceStep:
    """One decision from the kernel's truncate, sync and supcon."""
    ids = [rm.robot for rm in robot_models]
    truncs = [truncate(rm.automaton, s, n) for rm, s in zip(robot_models, state)]
    product = sync(*(t.automaton for t in truncs), name="G")
    labels = product.state_labels or ()
    # component state of a product state: the tuple of truncation-local indices
    local = [{t.automaton.label_of(i): i for i in range(t.automaton.num_states)} for t in truncs]
    comps = [tuple(m[x] for m, x in zip(local, lab if isinstance(lab, tuple) else (lab,))) for lab in labels]
    true_mark = [
        all(t.original[c] in rm.automaton.marked for t, rm, c in zip(truncs, robot_models, cs)) for cs in comps
    ]
    if reading == "window":
        terminal = [
            all(
                c in t.exact
                or not t.automaton.delta[c]
                or t.automaton.delta[c] == {}
                or t.original[c] in rm.automaton.marked
                for t, rm, c in zip(truncs, robot_models, cs)
            )
            for cs in comps
        ]
        g = product
        pending = terminal
    else:
        tr = truncate(product, product.initial or 0, n)
        g = tr.automaton
        orig = tr.original
        true_mark = [true_mark[o] for o in orig]
        comps = [comps[o] for o in orig]
        pending = [i in tr.exact for i in range(g.num_states)]
    if attitude == "optimistic":
        g = _marked_copy(g, [i for i in range(g.num_states) if pending[i] or true_mark[i]])
    else:
        drop = {i for i in range(g.num_states) if pending[i] and not true_mark[i]}
        kept = [i for i in range(g.num_states) if i not in drop]
        if g.initial in drop:
            return ReferenceStep(0, tuple(sorted(_uncontrollable_at(robot_models, state))), g.num_states)
        sub = subautomaton(g, kept)
        remap = {old: new for new, old in enumerate(kept)}
        true_mark = [true_mark[o] for o in kept]
        comps = [comps[o] for o in kept]
        g = _marked_copy(sub, [remap[i] for i in kept if true_mark[remap[i]]])
    cells = [tuple(rm.cells[t.original[c]] for rm, t, c in zip(robot_models, truncs, cs)) for cs in comps]
    keep = [i for i in range(g.num_states) if not _clashes(cells[i], ids, mutex, obstacles)]
    return _control(g, keep, _uncontrollable_at(robot_models, state))


def _uncontrollable_at(robot_models: Sequence[RobotAutomaton], state: Sequence[int]) -> set[int]:
    return {
        lab
        for rm, s in zip(robot_models, state)
        for lab in rm.automaton.delta[s]
        if not rm.automaton.events[lab].controllable
    }


class ChungBaseline:
    """Truncate the full plant at each state (needs the full product)."""

    def __init__(self, robot_models: Sequence[RobotAutomaton], mutex: MutexTable, budget: int | None = 2_000_000):
        self.models = list(robot_models)
        self.mutex = mutex
        self.plant = sync(*(rm.automaton for rm in self.models), name="PLANT", budget=budget)
        self._index = {lab: i for i, lab in enumerate(self.plant.state_labels or ())}
        self._label = [[rm.automaton.label_of(s) for s in range(rm.automaton.num_states)] for rm in self.models]
        self._cells = [
            tuple(m.cells[s] for m, s in zip(self.models, self._states(lab))) for lab in (self.plant.state_labels or ())
        ]

    def _states(self, lab: Hashable) -> tuple[int, ...]:
        lab = lab if isinstance(lab, tuple) else (lab,)
        return tuple(labels.index(x) for labels, x in zip(self._label, lab))

    def index_of(self, state: Sequence[int]) -> int:
        key = tuple(labels[s] for labels, s in zip(self._label, state))
        return self._index[key if len(key) > 1 else key[0]]

    def step(self, state: Sequence[int], n: int, attitude: str = "optimistic") -> ReferenceStep:
        """One decision: f^N(full plant, q), pending states by attitude, supcon."""
        q = self.index_of(state)
        tr = truncate(self.plant, q, n)
        g = tr.automaton
        ids = [rm.robot for rm in self.models]
        true_mark = [tr.original[i] in self.plant.marked for i in range(g.num_states)]
        pending = [i in tr.exact for i in range(g.num_states)]
        if attitude == "optimistic":
            g = _marked_copy(g, [i for i in range(g.num_states) if pending[i] or true_mark[i]])
            keep_orig = list(range(g.num_states))
        else:
            keep_orig = [i for i in range(g.num_states) if not pending[i] or true_mark[i]]
            g = _marked_copy(subautomaton(g, keep_orig), [k for k, i in enumerate(keep_orig) if true_mark[i]])
        keep = [
            k
            for k, i in enumerate(keep_orig)
            if not _clashes(self._cells[tr.original[i]], ids, self.mutex, frozenset())
        ]
        return _control(g, keep, _uncontrollable_at(self.models, state))
