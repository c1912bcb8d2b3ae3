"""The ``local`` reading's caches and closed form against the computations they replace.

- The closed form of one cell's local supervisor (online/cell_supervisor.py)
  against the product and the synthesis (``Shapes.synthesize``) on random
  window shapes: random DAGs of kept states (some in the cell, some pending
  or marked), edges to the free states of their levels, numbered in
  topological order or not, one to four robots, the cell an obstacle or not;
  |SUP_c(q)| and the enabled root edges of every robot must agree.
- The shape ids kept on windows against the signature computed afresh, at
  the states of random walks on random warehouses.
"""

from __future__ import annotations

import random
from collections import Counter

from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.online.cell_supervisor import closed_form_applies
from lookahead_dsl.online.local import Shapes, _signature
from lookahead_dsl.warehouse.instances import some_model


def _random_signature(rng: random.Random) -> tuple:
    """A shape: kept states 0..m-1 reachable from 0, edges forward in a
    hidden topological order, free targets (below 0) by level."""
    m = rng.randint(1, 6)
    order = [0] + rng.sample(range(1, m), m - 1) if rng.random() < 0.3 else list(range(m))
    rank = {u: k for k, u in enumerate(order)}  # the topological position of state u
    edges: dict[int, list[tuple[int, bool]]] = {u: [] for u in range(m)}
    for v in order[1:]:
        earlier = [u for u in range(m) if rank[u] < rank[v]]
        for u in rng.sample(earlier, rng.randint(1, min(2, len(earlier)))):
            edges[u].append((v, False))
    for u in range(m):
        if rng.random() < 0.4:
            edges[u].append((-rng.randint(1, 3), False))
        rng.shuffle(edges[u])
    in_c = rng.choice((0.2, 0.6))  # often several states in the cell: robots that leave it and come back
    return tuple((rng.random() < in_c, rng.random() < 0.3, rng.random() < 0.1, tuple(edges[u])) for u in range(m))


def test_the_closed_form_agrees_with_the_product_and_the_synthesis():
    rng = random.Random(7)
    shapes = Shapes("optimistic")
    seen = Counter()
    for _ in range(3000):
        k = rng.randint(1, 4)
        ids = tuple(shapes.shape_of(_random_signature(rng)) for _ in range(k))
        obstacle = k == 1 or rng.random() < 0.15
        fast = shapes._synthesize(ids, obstacle, None, 3)
        slow = shapes.synthesize(ids, obstacle, None, 3)
        assert fast == slow, ([shapes._shapes[s] for s in ids], obstacle)
        seen[obstacle, fast.size > 0, any(fast.enabled)] += 1
    # every kind of answer occurred many times
    assert all(seen[o, True, True] >= 50 for o in (False, True)) and seen[False, False, False] >= 50, seen


def test_a_robot_that_steps_out_of_the_cell_to_let_another_pass():
    """Robot 0 stands in c and must stop in c at the end, but can step out
    first; robot 1 must pass through c.  Only the closed form's third way
    completes this (robot 0 out, robot 1 through, robot 0 back)."""
    back = ((True, False, False, ((1, False),)), (False, False, False, ((2, False),)), (True, True, False, ()))
    through = ((False, False, False, ((1, False),)), (True, False, False, ((2, False),)), (False, True, False, ()))
    shapes = Shapes("optimistic")
    ids = (shapes.shape_of(back), shapes.shape_of(through))
    fast = shapes._synthesize(ids, False, None, 3)
    assert fast == shapes.synthesize(ids, False, None, 3)
    assert fast.enabled == (frozenset({0}), frozenset()) and fast.size > 0


def test_uncontrollable_shapes_take_the_synthesis():
    rng = random.Random(3)
    sig = _random_signature(rng)
    at_c, pending, marked, edges = sig[0]
    assert closed_form_applies(sig)
    assert not closed_form_applies(((at_c, pending, marked, edges + ((-1, True),)),) + sig[1:])


def test_shape_ids_kept_on_windows_equal_fresh_signatures():
    checked = 0
    for seed in range(6):
        rng = random.Random(seed)
        model, rms = some_model(seed, rng.randint(2, 4), rng.randint(4, 6), rng.randint(4, 6))
        sup = OnlineSupervisor(model, rms, reading="local")
        table = sup.local_table()
        q = sup.initial_state()
        for _ in range(30):
            table.sync(q)
            for rid in sup.robot_ids:
                w = table.windows[rid]
                for c in table.cells_of[rid]:
                    for _ in range(2):  # the second time from the window's memo
                        got = sup._shapes.shape(w, c, table.unc[rid])
                        fresh = sup._shapes.shape_of(_signature(w, c, sup._shapes.reduce, table.unc[rid]))
                        assert got == fresh
                        checked += 1
            d = sup.decide(q)
            if not d.enabled or sup.delivered(q):
                break
            q = sup.step(q, rng.choice(d.enabled))
    assert checked >= 500, checked
