"""Hypothesis strategies for small random automata (TCT conventions)."""

from __future__ import annotations

from hypothesis import strategies as st

from lookahead_dsl.automata import Automaton, Event


@st.composite
def automata(draw, name: str, labels: list[int], max_states: int = 4) -> Automaton:
    """A deterministic automaton whose alphabet is the labels it uses."""
    n = draw(st.integers(1, max_states))
    trans = []
    for s in range(n):
        for e in labels:
            if draw(st.integers(0, 2)) != 2:  # most moves exist (the simplest draw keeps one)
                trans.append((s, e, draw(st.integers(0, n - 1))))
    marked = [s for s in range(n) if not draw(st.booleans())]
    used = sorted({e for _, e, _ in trans})
    return Automaton.build(name, [Event.tct(e) for e in used], n, trans, marked=marked)
