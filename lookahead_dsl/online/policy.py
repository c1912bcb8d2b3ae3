"""Choice policies: which event of gamma(q) fires.

- ``smallest``: the smallest label (the default; the paper's run).
- ``largest``: the largest label.
- ``random``: uniformly at random from a seeded generator (reproducible).
- ``progress``: the move of the robot with the most moves still to make
  (ties: smallest label), which keeps the longest task moving and so
  shortens the makespan.
- ``late``: one event at a time, as ``progress``; with robots moving at once
  (:mod:`.parallel`) the late robots first, and a waiting robot holds off
  those that would meet it head on along its way (:mod:`.late`).
"""

from __future__ import annotations

import random
from collections import deque
from typing import Callable, Mapping, Sequence

from ..semantics.options import CHOICES, Choice, require


class ChoicePolicy:
    """A stateful chooser; ``remaining(label)`` gives the moves left of the label's robot."""

    def __init__(self, name: str, seed: int | None = 0) -> None:
        self.name: Choice = require(name, CHOICES, "choice policy")
        self.rng = random.Random(seed if seed is not None else 0)

    def choose(self, enabled: Sequence[int], remaining: Callable[[int], int] | None = None) -> int:
        """One label of ``enabled`` (non-empty)."""
        labels = sorted(enabled)
        if self.name == "smallest":
            return labels[0]
        if self.name == "largest":
            return labels[-1]
        if self.name == "random":
            return self.rng.choice(labels)
        rem: Callable[[int], int] = remaining or (lambda _l: 0)
        return min(labels, key=lambda lab: (-rem(lab), lab))

    def order(self, enabled: Sequence[int], remaining: Callable[[int], int] | None = None) -> list[int]:
        """Every label of ``enabled``, most preferred first (the host permits
        several moves at once, in this order)."""
        labels = sorted(enabled)
        if self.name == "largest":
            return labels[::-1]
        if self.name == "random":
            self.rng.shuffle(labels)
            return labels
        if self.name in ("progress", "late"):
            rem: Callable[[int], int] = remaining or (lambda _l: 0)
            return sorted(labels, key=lambda lab: (-rem(lab), lab))
        return labels


def moves_to_marker(
    delta: Sequence[Mapping[int, int]],
    marked: frozenset[int],
    free: Callable[[int, int], bool] | None = None,
) -> list[int]:
    """Fewest moves from each state to a marker state (large when none);
    ``free(s, t)``: the move s -> t counts for nothing (0-1 breadth first)."""
    n = len(delta)
    pred: list[list[int]] = [[] for _ in range(n)]
    for s, d in enumerate(delta):
        for t in d.values():
            pred[t].append(s)
    dist = [10**9] * n
    todo = deque(sorted(marked))
    for m in todo:
        dist[m] = 0
    while todo:
        t = todo.popleft()
        for s in pred[t]:
            w = 0 if free is not None and free(s, t) else 1
            if dist[s] > dist[t] + w:
                dist[s] = dist[t] + w
                if w:
                    todo.append(s)
                else:
                    todo.appendleft(s)
    return dist
