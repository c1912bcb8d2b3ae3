"""Keys in the order they were last touched, so that the server's heartbeat check
costs what has expired, not what is connected.

Every touch is at the current ``time.monotonic()``, which never goes back, so
moving a touched key to the end of an ordered dict keeps the keys sorted by
the time of their last touch: the stalest first.  :meth:`Recency.before`
reads from the front and stops at the first key touched since, so a tick
that finds nothing expired costs one look whatever the number of keys.  A
stall the server forgives (time it spent deciding, not listening) moves
every time on at once (:meth:`Recency.forgive`), which keeps the order.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Generic, Hashable, Iterator, TypeVar

K = TypeVar("K", bound=Hashable)


class Recency(Generic[K]):
    """Keys with the time each was last touched, stalest first (see the module)."""

    def __init__(self) -> None:
        self._at: OrderedDict[K, float] = OrderedDict()
        self._shift = 0.0  # added to every time stored: the stalls forgiven so far

    def touch(self, key: K, now: float) -> None:
        """``key`` was touched at ``now`` (no earlier than any touch before)."""
        self._at[key] = now - self._shift
        self._at.move_to_end(key)

    def get(self, key: K) -> float | None:
        """When ``key`` was last touched (stalls forgiven), or None."""
        at = self._at.get(key)
        return None if at is None else at + self._shift

    def discard(self, key: K) -> None:
        self._at.pop(key, None)

    def before(self, t: float) -> list[K]:
        """The keys last touched before ``t``, stalest first."""
        limit = t - self._shift
        out: list[K] = []
        for key, at in self._at.items():
            if at >= limit:
                break
            out.append(key)
        return out

    def oldest(self) -> K:
        return next(iter(self._at))

    def forgive(self, stall: float) -> None:
        """Every key was touched ``stall`` seconds later than it was."""
        self._shift += stall

    def __contains__(self, key: object) -> bool:
        return key in self._at

    def __len__(self) -> int:
        return len(self._at)

    def __iter__(self) -> Iterator[K]:
        return iter(list(self._at))
