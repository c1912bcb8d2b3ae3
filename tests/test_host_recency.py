"""The server's heartbeat bookkeeping (lookahead_dsl/host/recency.py): the keys
touched before a time, stalest first, read without looking at the others."""

from __future__ import annotations

import random

from lookahead_dsl.host.recency import Recency


class Counted(Recency[int]):
    """Counts the keys :meth:`before` looks at (the ones it returns and the one it stops at)."""

    looked = 0

    def before(self, t: float) -> list[int]:
        limit = t - self._shift
        out: list[int] = []
        for key, at in self._at.items():
            self.looked += 1
            if at >= limit:
                break
            out.append(key)
        return out


def test_before_agrees_with_a_plain_scan_of_random_touches():
    rng = random.Random(11)
    r: Recency[int] = Recency()
    last: dict[int, float] = {}
    now = 0.0
    for _ in range(3000):
        now += rng.random()
        key = rng.randrange(200)
        if rng.random() < 0.1:
            r.discard(key)
            last.pop(key, None)
        else:
            r.touch(key, now)
            last[key] = now
        if rng.random() < 0.05:
            stall = rng.random() * 5
            r.forgive(stall)
            last = {k: v + stall for k, v in last.items()}
            now += stall
        t = now - rng.random() * 60
        want = sorted((k for k, v in last.items() if v < t), key=lambda k: last[k])
        assert r.before(t) == want
        assert len(r) == len(last) and set(r) == set(last)
        assert all(abs(r.get(k) - v) < 1e-9 for k, v in last.items())


def test_a_tick_looks_at_the_expired_keys_and_one_more():
    r = Counted()
    for key in range(1000):
        r.touch(key, float(key))
    assert r.before(-1.0) == [] and r.looked == 1
    r.looked = 0
    assert r.before(5.0) == [0, 1, 2, 3, 4] and r.looked == 6
    for key in range(5):
        r.touch(key, 2000.0)
    r.looked = 0
    assert r.before(10.0) == [5, 6, 7, 8, 9] and r.looked == 6
    assert r.oldest() == 5


def test_a_forgiven_stall_moves_old_touches_on_and_not_new_ones():
    r: Recency[str] = Recency()
    r.touch("a", 1.0)
    r.forgive(10.0)
    r.touch("b", 12.0)
    assert r.get("a") == 11.0 and r.get("b") == 12.0
    assert r.before(11.5) == ["a"] and r.before(20.0) == ["a", "b"]
    r.discard("a")
    assert "a" not in r and r.get("a") is None and r.before(20.0) == ["b"]
