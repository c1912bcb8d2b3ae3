"""Who may be where: the mutex rules' zones, and the conflict graph over windows.

:class:`MutexTable` is the model's zones (:mod:`..warehouse.zones`: a
``cells`` rule makes each cell a zone of capacity 1, a ``zone`` rule one zone
of capacity K; waiting and delivery are exempt unless a rule lists them), the
one answer to "may these robots be at these cells at once?" for the product,
the banker's test and the host.  :func:`conflict_groups` splits robots into
independent groups: robots are joined when their windows enter one zone and
there are more of them than the zone holds; the groups are the connected
components of that graph (networkx).
"""

from __future__ import annotations

from typing import Iterable, Sequence

import networkx as nx

from ..semantics.model import Model, Mutex
from ..warehouse.zones import Zones
from .window import Window


class MutexTable(Zones):
    """The zones of a model's mutex rules, with what the product needs fast.

    ``uniform`` is true for the common case (one rule covering all robots
    and every cell except the exempt ones, one robot a cell, no zone rule);
    the product then needs only ``cell not in exempt`` per move.
    """

    def __init__(self, rules: Sequence[Mutex], exempt: Iterable[int], cells: Iterable[int] = ()) -> None:
        super().__init__(rules, cells)
        self.exempt = frozenset(exempt)
        self.uniform = any(r.cells is None and r.robots is None and not r.zone for r in rules) and not any(
            r.zone for r in rules
        )
        # cells where any two robots clash (a ``cells`` rule over every robot)
        self._one_each = frozenset().union(*(z.scope for z in self.rules if z.robots is None and not z.whole))

    @classmethod
    def of_model(cls, model: Model) -> MutexTable:
        """The table of ``model.mutex`` (none: one rule over every robot and grid
        cell, as the warehouse compiler reads it); waiting and delivery are exempt."""
        w = model.warehouse
        exempt = {w.waiting, w.delivery_cell} if w is not None else {0}
        grid = range(1, w.rows * w.cols + 1) if w is not None else ()
        return cls(model.mutex or (Mutex(),), exempt, grid)

    def blocked(self, robot: int, cells: Iterable[int], others: Iterable[tuple[int, int]]) -> frozenset[int]:
        """:meth:`Zones.blocked`, with the uniform case's shortcut: the cells
        the others stand on."""
        if not self.uniform:
            return super().blocked(robot, cells, others)
        cells = cells if isinstance(cells, (set, frozenset)) else set(cells)
        return frozenset(c for r, c in others if r != robot and c in cells and c not in self.exempt)

    def clash(self, a: int, b: int, cell: int) -> bool:
        """True when robots ``a`` and ``b`` (ids) may not both stand on ``cell``."""
        if a == b:
            return False
        if cell in self._one_each:
            return True
        return bool(self.crowds(a, cell, ((b, cell),)))

    def guarded(self, robot: int) -> bool:
        """True when some rule constrains ``robot`` at all."""
        return any(r.applies(robot) for r in self.rules)

    def cells_of(self, robot: int, cells: Iterable[int]) -> frozenset[int]:
        """The cells among ``cells`` that lie in a zone of a rule on ``robot``."""
        rules = [r for r in self.rules if r.applies(robot)]
        return frozenset(c for c in cells if any(c in r.scope for r in rules))


def conflict_graph(windows: Sequence[Window], mutex: MutexTable) -> nx.Graph:
    """Robots as nodes; the robots whose windows enter one zone are joined
    (a path through them) when there are more of them than the zone holds."""
    g = nx.Graph()
    g.add_nodes_from(w.robot for w in windows)
    entering: dict[tuple[int, int], list[int]] = {}
    for w in windows:
        a = w.robot
        cells = w.guarded if w.guarded is not None else mutex.cells_of(a, w.cells)
        for zone in mutex.zones_of(a, cells):
            entering.setdefault(zone, []).append(a)
    for zone, robots in entering.items():
        if len(robots) > mutex.capacity(zone):
            g.add_edges_from(zip(robots, robots[1:]))
    return g


def conflict_groups(windows: Sequence[Window], mutex: MutexTable) -> list[tuple[int, ...]]:
    """Independent groups of robot ids, each sorted, ordered by smallest id."""
    g = conflict_graph(windows, mutex)
    return sorted(tuple(sorted(c)) for c in nx.connected_components(g))
