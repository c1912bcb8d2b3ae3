"""The ``local`` reading's caches against the computations they replace.

- The shape ids kept on windows against the signature computed afresh, at
  the states of random walks on random warehouses.
"""

from __future__ import annotations

import random

from lookahead_dsl.online import OnlineSupervisor
from lookahead_dsl.online.local import _signature
from lookahead_dsl.warehouse.instances import some_model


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
