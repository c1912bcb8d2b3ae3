"""``admit K``: at most K robots on the grid at once.

A robot is *on the grid* while it holds a grid cell: from the start of its
move in from the waiting area (or from the delivery, to its next task) until
its move out to the delivery ends.  While K robots are on the grid, no other
robot may start a move in; the robots outside wait in the waiting area,
which holds any number.  Refusing a move is always safe, so the rule only
narrows what the supervisor enables: the safety property and the banker's
test are those of the run without it.  Robots outside the grid come last in
every completion order (they hold no cell), so a rescue never needs a move
in while the grid is full.

Why: a real warehouse jams when every robot enters at once.  On the MovingAI
warehouse of ``benchmarks/fleet.py`` with 1,000 robots, 760 enter at the
first tick and then at most a few move per tick for thousands of ticks;
``admit 142`` (what the importer writes there) delivers all 1,000 in about
700 ticks (docs/online.md has the figures).
"""

from __future__ import annotations

import heapq
from typing import Any, Callable, Iterable, Mapping


def enters(src: int, dst: int, off: frozenset[int]) -> bool:
    """A move from off the grid (waiting area, delivery) onto it."""
    return src in off and dst not in off


def on_grid(cells: Iterable[int], off: frozenset[int]) -> int:
    """How many of ``cells`` (one per robot) are grid cells."""
    return sum(1 for c in cells if c not in off)


class Floor:
    """The robots on the grid, kept up to date as moves start and end (robots
    moving at once); ``limit`` None admits everyone.

    A robot refused a move in waits in a queue, best first by ``key`` (the
    run's priority; a robot outside does not move, so its key holds while it
    waits).  When a robot leaves the grid, only as many of them as the grid
    has room for are asked again, so the work of a departure does not grow
    with the robots waiting outside.
    """

    def __init__(
        self,
        limit: int | None,
        off: frozenset[int],
        cells: Mapping[int, int],
        key: Callable[[int], Any] | None = None,
    ) -> None:
        self.limit = limit
        self.off = off
        self.robots = {r for r, c in cells.items() if c not in off}
        self.key: Callable[[int], Any] = key if key is not None else (lambda r: r)
        self._queue: list[tuple[Any, int]] = []  # (key, robot) refused a move in
        self._queued: set[int] = set()

    def full(self) -> bool:
        return self.limit is not None and len(self.robots) >= self.limit

    def admits(self, robot: int, src: int, dst: int) -> bool:
        """Whether the rule lets ``robot`` start the move ``src -> dst`` now
        (if not, ``robot`` waits in the queue)."""
        if enters(src, dst, self.off) and self.full():
            if robot not in self._queued:
                heapq.heappush(self._queue, (self.key(robot), robot))
                self._queued.add(robot)
            return False
        return True

    def started(self, robot: int, dst: int) -> None:
        if dst not in self.off:
            self.robots.add(robot)

    def ended(self, robot: int, dst: int) -> set[int]:
        """The move of ``robot`` into ``dst`` has ended: the robots to ask
        again (:meth:`vacancies`, when ``robot`` left the grid)."""
        if dst not in self.off or robot not in self.robots:
            return set()
        self.robots.discard(robot)
        return self.vacancies()

    def vacancies(self) -> set[int]:
        """The best robots of the queue, as many as the grid has room for
        (taken off the queue: one refused again goes back in)."""
        out: set[int] = set()
        room = self.limit - len(self.robots) if self.limit is not None else len(self._queue)
        while room > 0 and self._queue:
            _, r = heapq.heappop(self._queue)
            self._queued.discard(r)
            out.add(r)
            room -= 1
        return out
