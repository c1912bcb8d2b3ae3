"""The completion order's shortcuts give the answers of the plain searches.

- ``_search`` stops at once when a state every way to delivery passes (a
  cut) is blocked: it must then be a way that does not exist, and where it
  does not stop its answer is the plain depth-first search's;
- ``_avoids`` (kept answers) equals a fresh search around one cell;
- ``_must_pass`` (the cuts by cell) equals the scan of every state;
- ``MutexTable.clash``'s one-robot-a-cell shortcut equals the zone count.

Checked call by call on the fleet runs of random warehouse crops.
"""

from __future__ import annotations

from fleet_crops import random_instance as _random_instance

from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.online.conflicts import MutexTable
from lookahead_dsl.online.order import CompletionOrder
from lookahead_dsl.online.parallel import run_parallel


def _plain_search(order, rid, start, blocked):
    """Depth first over the whole model, no shortcut: a path to delivery or None."""
    rm = order.models[rid]
    marked, delta, cells = rm.automaton.marked, rm.automaton.delta, rm.cells
    seen, todo, parent = {start}, [start], {start: None}
    while todo:
        u = todo.pop()
        if u in marked:
            path = [u]
            while parent[path[-1]] is not None:
                path.append(parent[path[-1]])
            return path[::-1]
        for t in delta[u].values():
            if t not in seen and not blocked(cells[t]):
                seen.add(t)
                parent[t] = u
                todo.append(t)
    return None


def test_the_shortcuts_answer_as_the_plain_searches(monkeypatch):
    search, avoids, must_pass, clash = (
        CompletionOrder._search,
        CompletionOrder._avoids,
        CompletionOrder._must_pass,
        MutexTable.clash,
    )
    seen = {"cut": 0, "search": 0, "avoids": 0, "must_pass": 0, "clash": 0}

    dfs = CompletionOrder._dfs
    searched = [False]

    def counted_dfs(self, *args):
        searched[0] = True
        return dfs(self, *args)

    def checked_search(self, rid, start, blocked):
        searched[0] = False
        path, met = search(self, rid, start, blocked)
        plain = _plain_search(self, rid, start, blocked)
        assert (path is None) == (plain is None), (rid, start)
        if path is not None:
            cells = self.models[rid].cells
            assert path[0] == start and path[-1] in self.models[rid].automaton.marked
            assert not any(blocked(cells[s]) for s in path[1:])
        elif not searched[0] and start not in self.models[rid].automaton.marked:
            # the cut stopped it: one blocked cell, a cut's
            (cell,) = met
            assert blocked(cell) and any(self.models[rid].cells[s] == cell for s in self._cuts[rid])
            seen["cut"] += 1
        seen["search"] += 1
        return path, met

    def checked_avoids(self, rid, state, cell):
        got = avoids(self, rid, state, cell)
        assert got == (_plain_search(self, rid, state, lambda c: c == cell or c in self.obstacles) is not None)
        seen["avoids"] += 1
        return got

    def checked_must_pass(self, rid, state, cell):
        got = must_pass(self, rid, state, cell)
        rank, cuts, cells = self._rank[rid], self._cuts[rid], self.models[rid].cells
        want = any(s in cuts and rank[s] > rank[state] for s, c in enumerate(cells) if c == cell)
        assert got == want
        seen["must_pass"] += 1
        return got

    def checked_clash(self, a, b, cell):
        got = clash(self, a, b, cell)
        assert got == (a != b and bool(self.crowds(a, cell, ((b, cell),))))
        seen["clash"] += 1
        return got

    monkeypatch.setattr(CompletionOrder, "_dfs", counted_dfs)
    monkeypatch.setattr(CompletionOrder, "_search", checked_search)
    monkeypatch.setattr(CompletionOrder, "_avoids", checked_avoids)
    monkeypatch.setattr(CompletionOrder, "_must_pass", checked_must_pass)
    monkeypatch.setattr(MutexTable, "clash", checked_clash)
    for seed in range(5):
        model, rms = _random_instance(seed)
        run = run_parallel(OnlineSupervisor(model, rms), max_ticks=2000)
        assert run.outcome == "delivered"
    # the runs use every shortcut, and the cut stops both ways
    assert seen["search"] >= 500 and seen["cut"] >= 20, seen
    assert seen["avoids"] >= 20 and seen["must_pass"] >= 20, seen
    assert seen["clash"] >= 1000, seen


def test_clash_answers_as_the_zone_count_under_mixed_rules():
    """Rules over some robots, a zone of capacity 2 and one-robot-a-cell cells:
    every (robot, robot, cell) against the count, both answers occurring."""
    from lookahead_dsl.semantics.model import Mutex

    rules = (
        Mutex(cells=frozenset({1, 2}), robots=frozenset({1, 2})),
        Mutex(cells=frozenset({3, 4})),
        Mutex(cells=frozenset({5, 6, 7}), capacity=2, zone=True),
    )
    table = MutexTable(rules, exempt={0}, cells=range(1, 9))
    answers = []
    for a in range(1, 5):
        for b in range(1, 5):
            for cell in range(0, 9):
                got = table.clash(a, b, cell)
                assert got == (a != b and bool(table.crowds(a, cell, ((b, cell),)))), (a, b, cell)
                answers.append(got)
    assert table.clash(1, 2, 1) and not table.clash(1, 3, 1) and table.clash(1, 3, 3) and not table.clash(1, 3, 5)
    assert any(answers) and not all(answers)
