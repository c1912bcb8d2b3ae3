"""Checks: nonblocking, nonconflict (TCT) and isomorphism (TCT ``isomorph``).

>>> from .automaton import Automaton, Event
>>> g = Automaton.build("G", [Event(1, True)], 2, [(0, 1, 1)], marked=[1])
>>> is_nonblocking(g), isomorph(g, g.renamed("H"))
(True, True)
"""

from __future__ import annotations

from .automaton import Automaton
from .product import meet
from .structure import coreachable, reachable


def is_nonblocking(g: Automaton) -> bool:
    """Every reachable state can reach a marker state (an empty automaton is
    nonblocking)."""
    return reachable(g) <= coreachable(g)


def nonconflict(a: Automaton, b: Automaton) -> bool:
    """TCT ``nonconflict``: meet(a, b) is nonblocking."""
    return is_nonblocking(meet(a, b))


def isomorph(a: Automaton, b: Automaton) -> bool:
    """TCT ``isomorph``: equal up to a renumbering of states.

    Compares the transition structure with its event labels, the initial
    state and the marker states; state labels, names and declared-but-unused
    events are ignored.
    """
    if a.is_empty() or b.is_empty():
        return a.is_empty() and b.is_empty()
    if (a.num_states, a.num_transitions, len(a.marked)) != (b.num_states, b.num_transitions, len(b.marked)):
        return False
    assert a.initial is not None and b.initial is not None
    mapping = _match_from(a, b, {a.initial: b.initial})
    if mapping is None:
        return False
    if len(mapping) == a.num_states:
        return True
    return _match_rest(a, b, mapping)


def _match_from(a: Automaton, b: Automaton, mapping: dict[int, int]) -> dict[int, int] | None:
    """Extend a partial bijection along transitions (determinism makes it
    forced); ``None`` on a contradiction."""
    image = {v: k for k, v in mapping.items()}
    stack = list(mapping)
    while stack:
        x = stack.pop()
        y = mapping[x]
        da, db = a.delta[x], b.delta[y]
        if da.keys() != db.keys() or ((x in a.marked) != (y in b.marked)):
            return None
        for e, x2 in da.items():
            y2 = db[e]
            if x2 in mapping:
                if mapping[x2] != y2:
                    return None
            elif y2 in image:
                return None
            else:
                mapping[x2] = y2
                image[y2] = x2
                stack.append(x2)
    return mapping


def _match_rest(a: Automaton, b: Automaton, mapping: dict[int, int]) -> bool:
    """Unreachable parts: a general labelled-graph isomorphism (networkx)."""
    import networkx as nx
    from networkx.algorithms.isomorphism import DiGraphMatcher

    def graph(g: Automaton, fixed: dict[int, int] | None) -> nx.MultiDiGraph:
        h = nx.DiGraph()
        for s in range(g.num_states):
            tag = ("fixed", fixed[s]) if fixed is not None and s in fixed else ("free",)
            h.add_node(s, tag=(s in g.marked, tag))
        for src, label, dst in g.transitions():
            if h.has_edge(src, dst):
                h[src][dst]["labels"] = tuple(sorted(h[src][dst]["labels"] + (label,)))
            else:
                h.add_edge(src, dst, labels=(label,))
        return h

    ga = graph(a, mapping)
    gb = graph(b, {v: v for v in mapping.values()})
    matcher = DiGraphMatcher(
        ga, gb, node_match=lambda p, q: p["tag"] == q["tag"], edge_match=lambda p, q: p["labels"] == q["labels"]
    )
    return matcher.is_isomorphic()
