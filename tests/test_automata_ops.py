"""Unit tests of the kernel operations on small hand-made automata."""

import pytest
from small_factory import machine, small_factory, tct_automaton

from lookahead_dsl.automata import (
    Automaton,
    BudgetExceeded,
    Event,
    allevents,
    condat,
    coreachable,
    is_controllable,
    is_nonblocking,
    isomorph,
    meet,
    nonconflict,
    reachable,
    selfloop,
    subautomaton,
    supcon,
    sync,
    trim,
)


def test_small_factory_reproduces_tct_log():
    sf = small_factory()
    sizes = {k: (g.num_states, g.num_transitions) for k, g in sf.items()}
    assert sizes["MACH1"] == (3, 4) and sizes["MACH2"] == (3, 4)
    assert sizes["FACT"] == (9, 24)
    assert sizes["SPEC"] == (4, 22)
    assert sizes["SUPER"] == (12, 24)
    assert is_controllable(sf["FACT"], sf["SUPER"])
    assert is_nonblocking(sf["SUPER"])
    assert not is_controllable(sf["FACT"], trim(meet(sf["FACT"], sf["SPEC"])))


def test_small_factory_condat_matches_tct():
    sf = small_factory()
    # As printed by TCT's condat/printdat for SUPER (checked against pitct).
    expected = {0: [21], 1: [21], 2: [11], 3: [21], 8: [11], 10: [13], 11: [11]}
    assert condat(sf["FACT"], sf["SUPER"]) == expected


def test_sync_remembers_components_and_marks():
    m1, m2 = machine("M1", 1), machine("M2", 2)
    p = sync(m1, m2)
    assert p.state_labels[p.initial] == (0, 0)
    assert {p.state_labels[m] for m in p.marked} == {(0, 0)}
    for src, label, dst in p.transitions():
        a, b = p.state_labels[src], p.state_labels[dst]
        moved = [i for i in range(2) if a[i] != b[i] or label // 10 == i + 1]
        assert moved == [label // 10 - 1]
        g = (m1, m2)[moved[0]]
        assert g.step(a[moved[0]], label) == b[moved[0]]


def test_sync_shared_events_synchronise():
    a = tct_automaton("A", 2, [(0, 1, 1), (1, 3, 0)], [0])
    b = tct_automaton("B", 2, [(0, 3, 1), (1, 5, 0)], [0])
    p = sync(a, b)
    # 3 is shared: only when A is at 1 and B at 0.
    assert (p.num_states, p.num_transitions) == (4, 5)
    assert {(p.label_of(s), l) for s, l, _ in p.transitions() if l == 3} == {((1, 0), 3)}
    m = meet(a, b)
    assert m.num_states == 1 and m.num_transitions == 0  # 1 and 5 are blocked by the other


def test_sync_budget():
    ms = [machine(f"M{k}", k) for k in range(1, 4)]
    assert sync(*ms, budget=27).num_states == 27
    with pytest.raises(BudgetExceeded) as info:
        sync(*ms, budget=26)
    assert info.value.budget == 26


def test_sync_controllability_clash_is_an_error():
    a = Automaton.build("A", [Event(2, True)], 1, [(0, 2, 0)])
    b = Automaton.build("B", [Event(2, False)], 1, [(0, 2, 0)])
    with pytest.raises(ValueError):
        sync(a, b)


def test_reachable_coreachable_trim_subautomaton():
    g = tct_automaton("G", 5, [(0, 1, 1), (1, 3, 2), (3, 1, 0), (0, 5, 4)], [2])
    assert reachable(g) == {0, 1, 2, 4}
    assert coreachable(g) == {0, 1, 2, 3}
    t = trim(g)
    assert t.num_states == 3 and t.state_labels == (0, 1, 2)
    s = subautomaton(g, [0, 4])
    assert s.num_transitions == 1 and s.marked == frozenset()
    assert subautomaton(g, [1, 2]).is_empty()


def test_selfloop_and_allevents():
    g = tct_automaton("G", 2, [(0, 1, 1)], [1])
    s = selfloop(g, [2, 1])
    assert sorted(s.events) == [1, 2] and not s.events[2].controllable
    assert s.step(0, 1) == 1 and s.step(1, 1) == 1 and s.step(0, 2) == 0
    a = allevents(s)
    assert a.num_states == 1 and a.num_transitions == 2 and a.marked == {0}


def test_supcon_spec_event_plant_lacks_is_harmless():
    plant = tct_automaton("P", 2, [(0, 1, 1), (1, 2, 0)], [0])
    spec = tct_automaton("E", 2, [(0, 1, 1), (1, 2, 0), (0, 7, 0)], [0])
    sup = supcon(plant, spec)
    assert (sup.num_states, sup.num_transitions) == (2, 2)


def test_supcon_uncontrollable_escape_removes_states():
    # 1 leads to a state where uncontrollable 2 leaves the spec: disable 1.
    plant = tct_automaton("P", 3, [(0, 1, 1), (1, 2, 2), (0, 3, 0)], [0, 1, 2])
    spec = tct_automaton("E", 2, [(0, 1, 1), (0, 3, 0)], [0, 1])
    sup = supcon(plant, spec)
    assert (sup.num_states, sup.num_transitions) == (1, 1)
    assert condat(plant, sup) == {0: [1]}
    assert is_controllable(plant, sup)


def test_supcon_empty_and_blocking():
    plant = tct_automaton("P", 2, [(0, 2, 1)], [1])
    spec = tct_automaton("E", 1, [(0, 1, 0)], [0])
    assert supcon(plant, spec).is_empty()  # uncontrollable 2 is forbidden at once
    blocking = tct_automaton("B", 3, [(0, 1, 1), (0, 3, 2)], [2])
    sup = supcon(blocking, allevents(blocking))
    assert sup.num_states == 2 and is_nonblocking(sup)


def test_nonconflict_and_isomorph():
    a = tct_automaton("A", 2, [(0, 1, 1), (1, 3, 0)], [0])
    b = tct_automaton("B", 2, [(0, 1, 1), (1, 5, 0)], [0])
    assert nonconflict(a, a)
    assert not nonconflict(a, b)
    c = Automaton.build("C", list(a.events.values()), 2, [(1, 1, 0), (0, 3, 1)], initial=1, marked=[1])
    assert isomorph(a, c)
    d = Automaton.build("D", list(a.events.values()), 2, [(1, 1, 0), (0, 3, 1)], initial=1, marked=[0])
    assert not isomorph(a, d)
    assert isomorph(Automaton.empty("X", {}), Automaton.empty("Y", a.events))
    # unreachable parts are compared too
    e = tct_automaton("E", 3, [(0, 1, 1), (1, 3, 0), (2, 1, 2)], [0])
    f = tct_automaton("F", 3, [(0, 1, 1), (1, 3, 0), (2, 3, 2)], [0])
    assert isomorph(e, e.renamed("E2")) and not isomorph(e, f)


def test_supcon_uses_the_plants_controllability():
    plant = Automaton.build("P", [Event(2, True)], 2, [(0, 2, 1)], marked=[0, 1])
    spec = Automaton.build("E", [Event(2, False)], 1, [], marked=[0])
    sup = supcon(plant, spec)  # 2 is controllable in the plant: just disable it
    assert sup.num_states == 1 and sup.events[2].controllable


def test_product_size_counts_what_sync_and_meet_build():
    """The count that lets `tct sync` refuse a product before building it."""
    import random

    from lookahead_dsl.automata import BudgetExceeded, product_size

    rnd = random.Random(11)
    for _ in range(300):
        autos = []
        for i in range(rnd.randint(1, 3)):
            labels = rnd.sample([10, 11, 12, 13, 20, 21], rnd.randint(1, 4))
            n = rnd.randint(1, 6)
            moves = [(s, lab, rnd.randrange(n)) for s in range(n) for lab in labels if rnd.random() < 0.7]
            autos.append(Automaton.build(f"A{i}", [Event.tct(lab) for lab in labels], n, moves, 0, [0]))
        size, whole = sync(*autos).num_states, meet(*autos).num_states
        assert product_size(*autos, limit=size) == size
        assert product_size(*autos, shared_only=False, limit=whole) == whole
        if size > 1:
            with pytest.raises(BudgetExceeded):
                product_size(*autos, limit=size - 1)
    assert product_size(Automaton.empty("E", {}), autos[0], limit=5) == 0
