"""The supremal normal sublanguage (TCT ``supnorm``).

``supnorm(spec, plant, null)`` is TCT's ``supnorm(DES1, DES2, NULL)``: a trim
automaton whose marked language is the largest sublanguage of
L_m(spec) ∩ L_m(plant) that is (L_m(plant), P)-normal, P erasing ``null``:
K = L_m(plant) ∩ P⁻¹P(K).  It is

    (L_m(spec) ∩ L_m(plant)) − P⁻¹P(L_m(plant) − L_m(spec)),

built from the kernel's own operations: the plant strings the spec does not
mark (``meet`` with the spec's ``complement``), their projection
(``project``), its inverse image (``selfloop`` of the null events), its
complement, and the ``meet`` of spec, plant and that, trimmed and
minimised (TCT's result is minimal too).

>>> from .automaton import Automaton, Event
>>> ev = [Event(11, True), Event(12, False)]
>>> plant = Automaton.build("G", ev, 3, [(0, 11, 1), (0, 12, 2)], marked=[1, 2])
>>> spec = Automaton.build("E", ev, 2, [(0, 11, 1)], marked=[1])
>>> supnorm(spec, plant, [11, 12]).is_empty(), supnorm(spec, plant, [12]).num_states
(True, 2)
"""

from __future__ import annotations

from typing import Iterable, Mapping

from .automaton import Automaton, Event
from .minimize import minstate
from .product import meet, union_events
from .projection import project
from .structure import complement, selfloop, trim


def supnorm(
    spec: Automaton, plant: Automaton, null: Iterable[int], name: str = "", budget: int | None = None
) -> Automaton:
    """TCT ``supnorm`` (see the module docstring); the alphabet is the
    union of both.  Raises :class:`~.product.BudgetExceeded` above
    ``budget`` states in a product or the projection."""
    events = union_events([plant, spec])
    erased = sorted(set(null) & set(events))
    spec_all = _over(spec, events)
    unwanted = meet(plant, complement(spec_all), budget=budget)  # L_m(plant) - L_m(spec)
    seen = selfloop(project(unwanted, erased, budget=budget), [events[e] for e in erased])
    allowed = complement(_over(seen, events))  # outside P^-1 P(L_m(plant) - L_m(spec))
    return minstate(trim(meet(spec_all, plant, allowed, budget=budget)), name)


def _over(g: Automaton, events: Mapping[int, Event]) -> Automaton:
    """``g`` with the whole alphabet ``events`` (events it lacks label no
    transition)."""
    return Automaton(g.name, events, g.delta, g.initial, g.marked, g.state_labels)
