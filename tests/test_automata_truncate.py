"""f^N(G, q) against the paper's definition, computed naively from strings."""

from itertools import product as cartesian

import pytest
from des_strategies import automata
from hypothesis import given, settings
from hypothesis import strategies as st

from lookahead_dsl.automata import Automaton, Event, truncate

EVENTS = [Event(1, True), Event(3, True), Event(2, False), Event(5, True)]

# A small automaton with a cycle, a self-loop, a branch and one far marker.
#   0 -1-> 1 -1-> 2 -3-> 3 -1-> 4 (marked) ; 1 -2-> 0 ; 2 -2-> 2 ; 0 -3-> 5 -5-> 1
G = Automaton.build(
    "G",
    EVENTS,
    6,
    [(0, 1, 1), (1, 1, 2), (2, 3, 3), (3, 1, 4), (1, 2, 0), (2, 2, 2), (0, 3, 5), (5, 5, 1)],
    marked=[4],
)


def reach_by_strings(g, q, max_len):
    """{state: set of string lengths <= max_len that reach it from q}."""
    found = {q: {0}}
    labels = sorted(g.events)
    for n in range(1, max_len + 1):
        for word in cartesian(labels, repeat=n):
            s = q
            for e in word:
                s = g.step(s, e)
                if s is None:
                    break
            if s is not None:
                found.setdefault(s, set()).add(n)
    return found


def paper(g, q, n):
    qn = set(reach_by_strings(g, q, n))
    sigma = {e for s in qn for e, d in g.delta[s].items() if d in qn}
    delta = {(a, e, b) for a in qn for e, b in g.delta[a].items() if b in qn and e in sigma}
    return qn, sigma, delta, g.marked & qn


@pytest.mark.parametrize("q", [0, 2])
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_truncation_is_the_papers_definition(q, n):
    qn, sigma, delta, qm = paper(G, q, n)
    t = truncate(G, q, n)
    a = t.automaton
    orig = t.original
    assert sorted(orig) == sorted(qn)
    assert orig[a.initial] == q and a.initial == 0
    assert set(a.events) == sigma  # exactly Sigma^N
    assert {(orig[s], e, orig[d]) for s, e, d in a.transitions()} == delta
    assert {orig[m] for m in a.marked} == qm
    assert [a.label_of(i) for i in range(a.num_states)] == list(orig)


@pytest.mark.parametrize("q", [0, 2])
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_depth_frontier_and_exact(q, n):
    t = truncate(G, q, n)
    lengths = reach_by_strings(G, q, n)
    for i, s in enumerate(t.original):
        assert t.depth[i] == min(lengths[s])
    assert {t.original[i] for i in t.frontier} == {s for s, ls in lengths.items() if min(ls) == n}
    # |s| = N inside the truncation: all prefixes stay in Q^N by construction.
    inside = reach_by_strings(t.automaton, 0, n)
    assert t.exact == {s for s, ls in inside.items() if n in ls}
    assert t.frontier <= t.exact


def test_sigma_n_drops_events_leaving_the_window():
    t = truncate(G, 0, 1)  # Q^1 = {0, 1, 5}; 1 -1-> 2 leaves, 5 -5-> 1 and 1 -2-> 0 stay
    assert sorted(t.automaton.events) == [1, 2, 3, 5]
    t = truncate(G, 2, 1)  # Q^1 = {2, 3}: events 3 (2->3) and 2 (self-loop)
    assert sorted(t.automaton.events) == [2, 3]
    assert 1 not in t.automaton.events  # 3 -1-> 4 leaves Q^1


def test_marker_set_empty_until_the_marker_is_in_reach():
    assert not truncate(G, 0, 3).automaton.marked  # 4 is 4 steps from 0
    t = truncate(G, 0, 4)
    assert [t.original[m] for m in t.automaton.marked] == [4]
    assert truncate(G, 3, 1).automaton.marked


def test_exact_with_cycles_contains_nearer_states():
    t = truncate(G, 0, 2)  # 0 -1-> 1 -2-> 0 : 0 is reachable in exactly 2 steps
    assert 0 in t.exact and 0 not in t.frontier


def test_depth_zero_and_errors():
    t = truncate(G, 2, 0)
    assert t.automaton.num_states == 1 and t.automaton.num_transitions == 1  # self-loop on 2
    with pytest.raises(ValueError):
        truncate(G, 9, 1)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(g=automata("R", [1, 2, 3, 4], 5), n=st.integers(1, 4), data=st.data())
def test_truncation_on_random_automata(g, n, data):
    q = data.draw(st.integers(0, g.num_states - 1))
    qn, sigma, delta, qm = paper(g, q, n)
    t = truncate(g, q, n)
    orig = t.original
    assert set(orig) == qn and set(t.automaton.events) == sigma
    assert {(orig[s], e, orig[d]) for s, e, d in t.automaton.transitions()} == delta
    assert {orig[m] for m in t.automaton.marked} == qm
    inside = reach_by_strings(t.automaton, 0, n)
    assert t.exact == {s for s, ls in inside.items() if n in ls}
