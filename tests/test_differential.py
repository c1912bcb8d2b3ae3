"""Differential tests: our kernel against libFAUDES and TCT (pitct).

Hypothesis generates plants of several components (shared and private
events, controllable and uncontrollable, blocking components) and
specifications over the plant's events.  Against libFAUDES: sizes of
sync (Parallel), meet (Product), trim (Trim) and supcon (SupCon) agree and
the supervisors' marked languages are equal (``faudes.LanguageEquality``).
Against TCT: sync and supcon give the very same numbered automata, condat
the same control data, nonconflict and isomorph the same answers.

Projection, minimisation and complement on random automata: the same closed
and marked languages as libFAUDES' ``Project``, ``StateMin`` and
``LanguageComplement``, as many states as libFAUDES' ``StateMin`` of the
accessible part where the result is minimal, and TCT's own state counts
(and isomorphic results).  ``supnorm``: TCT's results (isomorphic), and the
language of its defining formula evaluated with libFAUDES' own operations.
``supreduce``: TCT's reduced supervisors (isomorphic), and with the plant
the supervisor's closed and marked languages (libFAUDES).  ``natobs``: our
observer check is libFAUDES' ``IsNaturalObserver``, the widened image passes
it, and where it is TCT's the observers are isomorphic.
"""

from __future__ import annotations

import itertools

import pytest
from conftest import require_module
from des_strategies import automata
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from peers import Tct, faudes_events, faudes_size, faudes_supnorm, to_faudes

from lookahead_dsl.automata import (
    Automaton,
    Event,
    complement,
    condat,
    is_controllable,
    is_nonblocking,
    isomorph,
    meet,
    minstate,
    natobs,
    nonconflict,
    observer_violation,
    project,
    reachable,
    selfloop,
    supcon,
    supnorm,
    supreduce,
    sync,
    trim,
)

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


# --- project, minstate, complement ---------------------------------------------

OPERAND_LABELS = [1, 2, 3, 4, 5, 6]


@st.composite
def operands(draw):
    """(automaton, null events to erase, extra events for the complement)."""
    g = draw(automata("G", OPERAND_LABELS, 6))
    null = draw(st.lists(st.sampled_from(sorted(g.events) or [1]), unique=True, max_size=3))
    extra = draw(st.sampled_from([[], [7], [8], [7, 8]]))
    return g, sorted(null), extra


def _same_languages(faudes, ours: Automaton, theirs) -> bool:
    """Equal marked and closed languages (the closed one: every accessible state marked)."""
    mine = to_faudes(faudes, ours)
    if not faudes.LanguageEquality(mine, theirs):
        return False
    closed = []
    for gen in (mine, theirs):
        c = faudes.Generator(gen)
        c.Accessible()
        c.InjectMarkedStates(c.States())
        closed.append(c)
    return faudes.LanguageEquality(*closed)


def _faudes_minimal_size(faudes, gen) -> int:
    accessible = faudes.Generator(gen)
    accessible.Accessible()
    smallest = faudes.Generator()
    faudes.StateMin(accessible, smallest)
    return smallest.Size()


@settings(max_examples=600, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(operands())
def test_project_minstate_complement_agree_with_libfaudes(case):
    faudes = require_module("faudes")
    g, null, extra = case
    event("something erased" if null else "nothing erased")
    fg = to_faudes(faudes, g)
    m = minstate(g)
    assert _same_languages(faudes, m, fg)
    assert m.num_states == _faudes_minimal_size(faudes, fg)
    p = project(g, null)
    fp = faudes.Generator()
    faudes.Project(fg, faudes_events(faudes, [e for e in g.events if e not in null]), fp)
    assert _same_languages(faudes, p, fp)
    assert p.num_states == _faudes_minimal_size(faudes, fp)
    assert sorted(p.events) == [e for e in sorted(g.events) if e not in null]
    c = complement(g, extra)
    fc = faudes.Generator()
    faudes.LanguageComplement(fg, faudes_events(faudes, sorted(set(g.events) | set(extra))), fc)
    assert _same_languages(faudes, c, fc)
    assert minstate(c).num_states == _faudes_minimal_size(faudes, fc)


@pytest.mark.filterwarnings("ignore:Too many number of state")
@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(case=operands())
def test_project_minstate_complement_agree_with_tct(case, tmp_path_factory):
    pitct = require_module("pitct")
    g, null, extra = case
    if not any(g.delta):  # TCT takes its alphabet from the transitions
        return
    tct = Tct(pitct, tmp_path_factory.mktemp("tct"))
    tct.create("G", g)
    pitct.minstate("M", "G")
    pitct.project("P", "G", null)
    pitct.complement("C", "G", extra)
    for ours, theirs in ((minstate(g), "M"), (project(g, null), "P"), (complement(g, extra), "C")):
        assert (ours.num_states, ours.num_transitions) == tct.size(theirs), theirs
        assert isomorph(ours, tct.automaton(theirs)), theirs


# --- supnorm, supreduce, natobs -----------------------------------------------

NORM_LABELS = [1, 2, 3, 4, 5]


@st.composite
def normality_cases(draw):
    """(spec, plant, null events)."""
    plant = draw(automata("G", NORM_LABELS, 5))
    spec = draw(automata("E", NORM_LABELS, 4))
    labels = sorted(set(plant.events) | set(spec.events))
    null = draw(st.lists(st.sampled_from(labels or [1]), unique=True, max_size=3))
    return spec, plant, sorted(null)


def _over(g: Automaton, labels) -> Automaton:
    return Automaton(g.name, {l: Event.tct(l) for l in labels}, g.delta, g.initial, g.marked)


@settings(max_examples=400, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(normality_cases())
def test_supnorm_agrees_with_libfaudes(case):
    faudes = require_module("faudes")
    spec, plant, null = case
    labels = sorted(set(plant.events) | set(spec.events))
    ours = supnorm(spec, plant, null)
    event("empty" if ours.is_empty() else "not empty")
    theirs = faudes_supnorm(
        faudes, to_faudes(faudes, _over(spec, labels)), to_faudes(faudes, _over(plant, labels)), labels, null
    )
    assert _same_languages(faudes, _over(ours, labels), theirs)
    assert ours.num_states == _faudes_minimal_size(faudes, theirs)


@pytest.mark.filterwarnings("ignore:Too many number of state")
@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(case=normality_cases())
def test_supnorm_agrees_with_tct(case, tmp_path_factory):
    pitct = require_module("pitct")
    spec, plant, null = case
    if not any(spec.delta) or not any(plant.delta):
        return
    tct = Tct(pitct, tmp_path_factory.mktemp("tct"))
    tct.create("G", plant)
    tct.create("E", spec)
    pitct.supnorm("N", "G", "E", null)  # pitct's order: TCT's supnorm(E, G, NULL)
    ours = supnorm(spec, plant, null)
    theirs = tct.automaton("N") if tct.size("N")[0] else None
    same = ours.is_empty() if theirs is None else not ours.is_empty() and isomorph(ours, theirs)
    event("the same as TCT's" if same else "TCT's is smaller")
    if not same:  # about 1 case in 100: TCT's is then a smaller sublanguage of ours, the supremal one (above)
        assert theirs is not None and isomorph(minstate(trim(meet(_over(theirs, ours.events), ours))), minstate(theirs))


def _reduction_case(case):
    comps, spec = case
    plant = sync(*comps)
    return plant, supcon(plant, spec)


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(cases())
def test_supreduce_keeps_the_control_action(case):
    faudes = require_module("faudes")
    plant, sup = _reduction_case(case)
    small = supreduce(plant, sup)
    event("reduced" if small.num_states < sup.num_states else "not reduced")
    assert small.num_states <= sup.num_states
    labels = sorted(plant.events)
    closed_loop = meet(plant, small)
    assert _same_languages(faudes, _over(closed_loop, labels), to_faudes(faudes, _over(sup, labels)))


@pytest.mark.filterwarnings("ignore:Too many number of state")
@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(case=cases())
def test_supreduce_agrees_with_tct(case, tmp_path_factory):
    pitct = require_module("pitct")
    plant, sup = _reduction_case(case)
    if sup.is_empty():
        return
    tct = Tct(pitct, tmp_path_factory.mktemp("tct"))
    tct.create("PLANT", plant)
    tct.create("SUP", sup)
    pitct.condat("DAT", "PLANT", "SUP")
    pitct.supreduce("RED", "PLANT", "SUP", "DAT")
    small = supreduce(plant, sup, tct.condat("PLANT", "SUP"))
    assert small.num_states == pitct.statenum("RED")
    assert isomorph(small, tct.automaton("RED"))


@pytest.mark.parametrize("spec, plant, sup", [("small_factory", "FACT", "SUPER"), ("transfer_line", "TL", "TLSUP")])
def test_supreduce_of_the_example_supervisors_is_tcts(spec, plant, sup, tmp_path):
    pitct = require_module("pitct")
    from conftest import ROOT

    from lookahead_dsl.api import evaluate, load

    named = evaluate(load(str(ROOT / "specs" / f"{spec}.des")))
    tct = Tct(pitct, tmp_path)
    tct.create("PLANT", named[plant])
    tct.create("SUP", named[sup])
    pitct.condat("DAT", "PLANT", "SUP")
    pitct.supreduce("RED", "PLANT", "SUP", "DAT")
    small = supreduce(named[plant], named[sup])
    assert small.num_states < named[sup].num_states
    assert isomorph(small, tct.automaton("RED"))


@st.composite
def observer_cases(draw):
    g = trim(draw(automata("G", [10, 11, 12, 13, 14, 15], 6)))
    image = draw(st.lists(st.sampled_from(sorted(g.events) or [10]), unique=True, min_size=1, max_size=4))
    return g, sorted(image)


@settings(max_examples=400, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(observer_cases())
def test_natobs_agrees_with_libfaudes(case):
    faudes = require_module("faudes")
    g, image = case
    fg = to_faudes(faudes, g)
    is_observer = observer_violation(g, image) is None
    event("observer" if is_observer else "not an observer")
    assert is_observer == faudes.IsNaturalObserver(fg, faudes_events(faudes, [e for e in image if e in g.events]))
    observed, wider = natobs(g, image)
    assert set(image) & set(g.events) <= set(wider) <= set(g.events)
    assert faudes.IsNaturalObserver(fg, faudes_events(faudes, wider))
    fp = faudes.Generator()
    faudes.Project(fg, faudes_events(faudes, wider), fp)
    assert _same_languages(faudes, observed, fp) and observed.num_states == _faudes_minimal_size(faudes, fp)


@pytest.mark.filterwarnings("ignore:Too many number of state")
@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(case=observer_cases())
def test_natobs_against_tct(case, tmp_path_factory):
    """TCT's widening is another heuristic: the image is often the same
    (then so is the observer), sometimes smaller (counted, see the note)."""
    pitct = require_module("pitct")
    g, image = case
    if g.is_empty() or not any(g.delta):
        return
    tct = Tct(pitct, tmp_path_factory.mktemp("tct"))
    tct.create("G", g)
    pitct.natobs("OBS", "EXT", "G", image)
    theirs = sorted({e for _, e, _ in tct.automaton("EXT").transitions()})
    observed, ours = natobs(g, image)
    event(
        "the same image as TCT"
        if ours == theirs
        else "a larger image than TCT's"
        if len(ours) > len(theirs)
        else "another image than TCT's"
    )
    assert observer_violation(g, theirs) is None  # both are observers
    if ours == theirs:
        assert isomorph(observed, tct.automaton("OBS"))
