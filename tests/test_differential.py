"""Differential tests: our kernel against libFAUDES and TCT (pitct).

Hypothesis generates plants of several components (shared and private
events, controllable and uncontrollable, blocking components) and
specifications over the plant's events.  Against libFAUDES: sizes of
sync (Parallel), meet (Product), trim (Trim) and supcon (SupCon) agree and
the supervisors' marked languages are equal (``faudes.LanguageEquality``).
Against TCT: sync and supcon give the very same numbered automata, condat
the same control data, nonconflict and isomorph the same answers.
"""

from __future__ import annotations

import itertools

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from conftest import require_module
from lookahead_dsl.automata import (
    Automaton,
    condat,
    is_controllable,
    is_nonblocking,
    isomorph,
    meet,
    nonconflict,
    reachable,
    selfloop,
    supcon,
    sync,
    trim,
)
from des_strategies import automata
from peers import Tct, faudes_size, to_faudes

LABELS = [1, 2, 3, 4, 5, 6, 7, 8]  # odd controllable, even uncontrollable (TCT)


@st.composite
def cases(draw):
    """(components, spec): 2-3 components over overlapping alphabets, and a
    specification over the plant's events."""
    k = draw(st.integers(2, 4))
    comps = []
    for i in range(k):
        alphabet = draw(st.lists(st.sampled_from(LABELS), min_size=1, max_size=4, unique=True))
        comps.append(draw(automata(f"G{i}", sorted(alphabet), 3)))
    plant_labels = sorted({e for g in comps for e in g.events})
    extra = draw(st.sampled_from([[], [9], [10]]))  # spec events the plant lacks
    spec = draw(automata("E", plant_labels + extra or [1], 5))
    if draw(st.integers(0, 3)) != 3:  # mostly, as in TCT practice, leave uncontrollable events free
        spec = selfloop(spec, [e for e in plant_labels if e % 2 == 0])
    return comps, spec


def _classify(comps, spec, plant, sup):
    shared = any(set(a.events) & set(b.events) for a, b in itertools.combinations(comps, 2))
    event("shared events" if shared else "no shared events")
    event("blocking plant" if not is_nonblocking(plant) else "nonblocking plant")
    event("empty supervisor" if sup.is_empty() else "non-empty supervisor")
    if set(spec.events) - set(plant.events):
        event("spec events the plant lacks")
    if any(not e.controllable for e in plant.events.values()):
        event("uncontrollable events")


def _renumbered(g: Automaton) -> Automaton:
    n = g.num_states
    perm = [0] + list(range(n - 1, 0, -1))
    trans = [(perm[a], e, perm[b]) for a, e, b in g.transitions()]
    return Automaton.build("TWIN", g.events.values(), n, trans, marked=[perm[m] for m in g.marked])


def _faudes_plant(faudes, comps):
    fp = to_faudes(faudes, comps[0])
    for g in comps[1:]:
        nxt = faudes.System()
        faudes.Parallel(fp, to_faudes(faudes, g), nxt)
        fp = nxt
    return fp


def _spec_over(spec: Automaton, plant: Automaton) -> Automaton:
    """The spec over exactly the plant's alphabet, as libFAUDES wants: spec
    transitions on events the plant lacks could never occur, so drop them."""
    delta = [{e: d for e, d in row.items() if e in plant.events} for row in spec.delta]
    return Automaton(spec.name, plant.events, delta, spec.initial, spec.marked)


@settings(max_examples=1000, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(cases())
def test_sync_and_supcon_agree_with_libfaudes(case):
    faudes = require_module("faudes")
    comps, spec = case
    plant = sync(*comps)
    sup = supcon(plant, spec)
    _classify(comps, spec, plant, sup)
    fplant = _faudes_plant(faudes, comps)
    assert (plant.num_states, plant.num_transitions) == faudes_size(fplant)
    fmeet = faudes.Generator()
    faudes.Product(to_faudes(faudes, comps[0]), to_faudes(faudes, comps[1]), fmeet)
    m = meet(comps[0], comps[1])
    assert (m.num_states, m.num_transitions) == faudes_size(fmeet)
    ftrim = faudes.System(fplant)
    ftrim.Trim()
    trimmed = trim(plant)
    assert (trimmed.num_states, trimmed.num_transitions) == faudes_size(ftrim)
    fsup = faudes.Generator()
    faudes.SupCon(fplant, to_faudes(faudes, _spec_over(spec, plant)), fsup)
    assert (sup.num_states, sup.num_transitions) == faudes_size(fsup)
    assert faudes.LanguageEquality(fsup, to_faudes(faudes, sup))
    assert is_controllable(plant, sup) and is_nonblocking(sup)
    assert reachable(sup) == set(range(sup.num_states))


@pytest.mark.filterwarnings("ignore:Too many number of state")
@settings(max_examples=100, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(case=cases())
def test_sync_and_supcon_agree_with_tct(case, tmp_path_factory):
    pitct = require_module("pitct")
    comps, spec = case
    tct = Tct(pitct, tmp_path_factory.mktemp("tct"))
    names = [tct.create(g.name, g) for g in comps]
    tct.create("E", spec)
    plant = sync(*comps)
    pitct.sync("PLANT", *names)
    assert (plant.num_states, plant.num_transitions) == tct.size("PLANT")
    tplant = tct.automaton("PLANT")  # same numbering as TCT's
    assert sorted(plant.transitions()) == sorted(tplant.transitions()) and plant.marked == tplant.marked
    assert nonconflict(plant, spec) == pitct.nonconflict("PLANT", "E")
    assert isomorph(comps[0], comps[1]) == pitct.isomorph(comps[0].name, comps[1].name)
    twin = _renumbered(comps[0])  # states 1.. in reverse order, 0 stays initial
    assert isomorph(comps[0], twin)
    if reachable(twin) == set(range(twin.num_states)):  # TCT misses unreachable twins
        tct.create("TWIN", twin)
        assert pitct.isomorph(comps[0].name, "TWIN")
    sup = supcon(plant, spec)
    _classify(comps, spec, plant, sup)
    pitct.supcon("SUP", "PLANT", "E")
    assert (sup.num_states, sup.num_transitions) == tct.size("SUP")
    if not sup.is_empty():
        tct.create("OURS", sup)
        assert pitct.isomorph("OURS", "SUP")
        # on TCT's own plant, supcon numbers states as TCT does, and condat
        # gives TCT's control data
        tsup = tct.automaton("SUP")
        assert sorted(supcon(tplant, spec).transitions()) == sorted(tsup.transitions())
        assert condat(tplant, tsup) == tct.condat("PLANT", "SUP")
