"""Rejected messages, counted per peer: the first few are logged one by one, the
rest summed up in one record per peer every few seconds (counts by reason).

A peer is the address a connection comes from, with the robot it has said
``hello`` as, if any: a robot's own rejections (a ``done`` repeated after a
reconnection) are not drowned by a flood from its address.  The tables are
bounded: at most :data:`MAX_PEERS` peers (the rest count as one peer
``other``) and :data:`MAX_REASONS` reasons per peer (the rest as ``other``);
a reason's numbers are counted as ``N`` (``duplicate done N``).
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass

FIRST = 5  # rejections per peer logged one by one
PERIOD_S = 5.0  # seconds between two summaries of one peer
MAX_PEERS = 1024
MAX_REASONS = 16
REASON_CHARS = 80

Peer = tuple[str, "int | None"]  # (address, robot or None)


def peer_address(peer: str) -> str:
    """``1.2.3.4:5678`` -> ``1.2.3.4`` (``[::1]:5678`` -> ``[::1]``)."""
    head, sep, port = peer.rpartition(":")
    return head if sep and port.isdigit() else peer


def reason_class(reason: str) -> str:
    return re.sub(r"-?\d+", "N", reason)[:REASON_CHARS]


@dataclass
class Summary:
    """Rejections of one peer not logged one by one, over ``seconds``."""

    peer: Peer
    counts: dict[str, int]
    seconds: float


class RejectionCounter:
    """Decides which rejections are logged and gathers the rest (see the module)."""

    def __init__(self, first: int = FIRST, period: float = PERIOD_S) -> None:
        self.first = first
        self.period = period
        self._logged: dict[Peer, int] = {}
        self._held: dict[Peer, Counter[str]] = {}
        self._since: dict[Peer, float] = {}

    def note(self, peer: Peer, reason: str, now: float) -> bool:
        """Count one rejection; True when it is to be logged by itself."""
        if peer not in self._logged and len(self._logged) >= MAX_PEERS:
            peer = ("other", None)
        n = self._logged.get(peer, 0)
        if n < self.first:
            self._logged[peer] = n + 1
            return True
        held = self._held.setdefault(peer, Counter())
        self._since.setdefault(peer, now)
        why = reason_class(reason)
        if why not in held and len(held) >= MAX_REASONS:
            why = "other"
        held[why] += 1
        return False

    def due(self, now: float, everything: bool = False) -> list[Summary]:
        """The summaries whose period is over (``everything``: all held, at the end)."""
        out = []
        for peer, since in list(self._since.items()):
            if everything or now - since >= self.period:
                counts = self._held.pop(peer)
                del self._since[peer]
                out.append(Summary(peer, dict(sorted(counts.items())), round(now - since, 3)))
        return out
