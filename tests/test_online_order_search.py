"""The completion order's detour repair (``online/order.py`` ``_detour``)
gives the answers of the plain loop it replaced: widening back along the
witness one state at a time with a breadth-first search from each (states
seen by one search dead for the next), even from a state with nothing new
to search.  Checked call by call on the fleet runs of random warehouse crops."""

from __future__ import annotations

from fleet_crops import random_instance as _random_instance

from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.online.order import CompletionOrder
from lookahead_dsl.online.parallel import run_parallel


def _plain_detour(order, rid, cells_in_way, blocked, empty):
    """The repair as a plain widening loop: (start, states, join) or None, the cells met."""
    w = order.wit[rid]
    rm = order.models[rid]
    bad = [s for c in cells_in_way for s in w.at.get(c, ())]
    met: set[int] = set()
    if not bad:
        return (w.head, (), None), met
    for s in bad:
        if s in order._cuts[rid]:
            return None, {rm.cells[s]}
    rank = order._rank[rid]
    last = max(rank[s] for s in bad)
    p = w.prv[min(bad, key=rank.__getitem__)]
    dead: set[int] = set()
    delta = rm.automaton.delta
    while True:
        if all(t in dead for t in delta[p].values()):
            empty[0] += 1  # a search that can find nothing new
        path = order._bfs(rid, p, blocked, w.prv, last, dead, met)
        if path is not None:
            return (p, tuple(path[1:-1]), path[-1]), met
        if p == w.head:
            return None, met
        p = w.prv[p]


def test_the_detour_search_answers_as_the_plain_search(monkeypatch):
    detour = CompletionOrder._detour
    compared, empty = [0], [0]

    def checked(self, rid, cells, blocked):
        cells = tuple(cells)
        edit, met = detour(self, rid, cells, blocked)
        want, want_met = _plain_detour(self, rid, cells, blocked, empty)
        got = None if edit is None else (edit.start, edit.states, edit.join)
        assert (got, met) == (want, want_met)
        compared[0] += 1
        return edit, met

    monkeypatch.setattr(CompletionOrder, "_detour", checked)
    for seed in range(6):
        model, rms = _random_instance(seed)
        run = run_parallel(OnlineSupervisor(model, rms), max_ticks=2000)
        assert run.outcome == "delivered"
    assert compared[0] >= 1000  # the runs ask for many repairs ...
    assert empty[0] >= 100  # ... and some widen past states with nothing new to search
