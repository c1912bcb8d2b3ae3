"""The mutex rules as one mechanism: robots counted per zone against its capacity.

``mutex zone CELLS capacity K [robots IDS]`` makes its cells one zone that
holds at most K of the rule's robots at once.  ``mutex cells CELLS [robots
IDS]`` is the same rule with every listed cell a zone of its own of capacity
1 (no two of the robots in one cell).  A rule without cells covers every grid
cell; the waiting area and the delivery lie outside the grid, so they hold
any number of robots unless a rule lists them.

A robot counts once in a zone however many of its cells lie there, so a
robot may be listed at several cells (where it stands and where it is
moving, as the host counts it).  Every question the compiler, the online
supervisor and the host ask of the rules is answered from
:meth:`ZoneRule.inside`: who is in which zone.

>>> from lookahead_dsl.semantics.model import Mutex
>>> zones = Zones([Mutex(frozenset({21, 22, 23}), capacity=2, zone=True)], range(1, 31))
>>> zones.respects([(1, 21), (2, 23), (3, 5)]), zones.respects([(1, 21), (2, 23), (3, 22)])
(True, False)
>>> zones.crowds(3, 22, [(1, 21), (2, 23)])
(1, 2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

from ..semantics.model import Mutex

Placed = Iterable[tuple[int, int]]  # (robot id, cell) pairs


@dataclass(frozen=True)
class ZoneRule:
    """One mutex rule: its cells (``scope``), robots (None: all) and zones.

    ``whole``: the scope is one zone (a ``zone`` rule); otherwise each cell is
    its own zone (a ``cells`` rule, capacity 1)."""

    scope: frozenset[int]
    robots: frozenset[int] | None
    capacity: int
    whole: bool

    def applies(self, robot: int) -> bool:
        return self.robots is None or robot in self.robots

    def zone(self, cell: int) -> int | None:
        """The zone ``cell`` lies in (-1 for a whole zone), None outside the rule."""
        if cell not in self.scope:
            return None
        return -1 if self.whole else cell

    def inside(self, placed: Placed) -> dict[int, set[int]]:
        """Zone -> the rule's robots in it."""
        out: dict[int, set[int]] = {}
        scope, robots, whole = self.scope, self.robots, self.whole
        for robot, cell in placed:
            if cell in scope and (robots is None or robot in robots):
                key = -1 if whole else cell
                got = out.get(key)
                if got is None:
                    out[key] = {robot}
                else:
                    got.add(robot)
        return out

    def overfull(self, placed: Placed) -> bool:
        """Some zone holds more of the rule's robots than its capacity."""
        return any(len(rs) > self.capacity for rs in self.inside(placed).values())


class Zones:
    """The zones of a model's mutex rules."""

    def __init__(self, rules: Sequence[Mutex], grid: Iterable[int]) -> None:
        cells = frozenset(grid)
        self.rules = tuple(
            ZoneRule(r.cells if r.cells is not None else cells, r.robots, r.capacity, r.zone) for r in rules
        )

    def respects(self, placed: Placed) -> bool:
        """No zone holds more robots than its capacity."""
        placed = tuple(placed)
        return not any(rule.overfull(placed) for rule in self.rules)

    def judge(self, ids: Sequence[int]) -> Callable[[Sequence[int]], bool]:
        """:meth:`respects` for robots ``ids`` (distinct), each at the cell of
        its index in the tuple the function is given: the plant's states,
        counted without building the zones' sets (the same count, resolved
        to robot indices once)."""
        rules = [(tuple(i for i, r in enumerate(ids) if rule.applies(r)), rule) for rule in self.rules]

        def respects(cells: Sequence[int]) -> bool:
            for members, rule in rules:
                scope, whole, capacity = rule.scope, rule.whole, rule.capacity
                count: dict[int, int] = {}
                for i in members:
                    c = cells[i]
                    if c in scope:
                        key = -1 if whole else c
                        n = count[key] = count.get(key, 0) + 1
                        if n > capacity:
                            return False
            return True

        return respects

    def crowds(self, robot: int, cell: int, others: Placed) -> tuple[int, ...]:
        """The robots of ``others`` that share with ``robot`` at ``cell`` a
        zone that would then hold more robots than its capacity (sorted;
        empty: the rules let ``robot`` be there)."""
        found: set[int] = set()
        others = list(others)
        for rule in self.rules:
            key = rule.zone(cell)
            if key is None or not rule.applies(robot):
                continue
            there = rule.inside(others).get(key, set()) - {robot}
            if len(there) + 1 > rule.capacity:
                found |= there
        return tuple(sorted(found))

    def blocked(self, robot: int, cells: Iterable[int], others: Placed) -> frozenset[int]:
        """The cells among ``cells`` where ``robot`` may not be while
        ``others`` stay where they are (:meth:`crowds` for many cells)."""
        out: set[int] = set()
        others = [(r, c) for r, c in others if r != robot]
        cells = cells if isinstance(cells, (set, frozenset)) else set(cells)
        for rule in self.rules:
            if not rule.applies(robot):
                continue
            full = {key for key, rs in rule.inside(others).items() if len(rs) + 1 > rule.capacity}
            if rule.whole:  # one zone: all of its cells or none
                out.update(rule.scope & cells if full else ())
            else:  # a zone per cell: the full zones are the cells themselves
                out.update(full & cells)
        return frozenset(out)

    def zones_of(self, robot: int, cells: Iterable[int]) -> set[tuple[int, int]]:
        """The zones (rule index, zone) ``robot`` may enter through ``cells``."""
        out: set[tuple[int, int]] = set()
        cells = tuple(cells)
        for k, rule in enumerate(self.rules):
            if rule.applies(robot):
                out.update((k, key) for key in map(rule.zone, cells) if key is not None)
        return out

    def capacity(self, zone: tuple[int, int]) -> int:
        return self.rules[zone[0]].capacity
