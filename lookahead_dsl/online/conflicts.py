"""Who may not share which cell: the mutex rules, and the conflict graph over windows.

:class:`MutexTable` answers "may robots a and b be in cell c together?" from
the model's ``mutex`` rules (waiting and delivery are exempt unless a rule
lists them).  :func:`conflict_groups` splits robots into independent groups:
two robots are joined when their windows share a cell at which they clash;
the groups are the connected components of that graph (networkx).
"""

from __future__ import annotations

from typing import Iterable, Sequence

import networkx as nx

from ..semantics.model import Model, Mutex
from .window import Window


class MutexTable:
    """The collision relation of a model's mutex rules.

    ``uniform`` is true for the common case (one rule set covering all robots
    and every cell except the exempt ones); the product then needs only
    ``cell not in exempt`` per move.
    """

    def __init__(self, rules: Sequence[Mutex], exempt: Iterable[int], cells: Iterable[int] = ()) -> None:
        self.rules = tuple(rules)
        self.exempt = frozenset(exempt)
        self.uniform = any(r.cells is None and r.robots is None for r in self.rules)
        self._grid = frozenset(cells)

    @classmethod
    def of_model(cls, model: Model) -> MutexTable:
        """The table of ``model.mutex`` (none: one rule over every robot and grid
        cell, as the warehouse compiler reads it); waiting and delivery are exempt."""
        w = model.warehouse
        exempt = {w.waiting, w.delivery_cell} if w is not None else {0}
        grid = range(1, w.rows * w.cols + 1) if w is not None else ()
        return cls(model.mutex or (Mutex(),), exempt, grid)

    def clash(self, a: int, b: int, cell: int) -> bool:
        """True when robots ``a`` and ``b`` (ids) may not share ``cell``."""
        if a == b:
            return False
        for r in self.rules:
            if r.robots is not None and (a not in r.robots or b not in r.robots):
                continue
            if r.cells is None:
                if cell not in self.exempt:
                    return True
            elif cell in r.cells:
                return True
        return False

    def guarded(self, robot: int) -> bool:
        """True when some rule constrains ``robot`` at all."""
        return any(r.robots is None or robot in r.robots for r in self.rules)

    def cells_of(self, robot: int, cells: Iterable[int]) -> frozenset[int]:
        """The cells among ``cells`` where ``robot`` can clash with some robot."""
        out = set()
        for c in cells:
            for r in self.rules:
                if r.robots is not None and robot not in r.robots:
                    continue
                if (r.cells is None and c not in self.exempt) or (r.cells is not None and c in r.cells):
                    out.add(c)
                    break
        return frozenset(out)


def conflict_graph(windows: Sequence[Window], mutex: MutexTable) -> nx.Graph:
    """Robots as nodes, an edge where two windows share a cell they clash at."""
    g = nx.Graph()
    g.add_nodes_from(w.robot for w in windows)
    seen: dict[int, list[int]] = {}
    for w in windows:
        a = w.robot
        cells = w.guarded if w.guarded is not None else mutex.cells_of(a, w.cells)
        for c in cells:
            others = seen.setdefault(c, [])
            for b in others:
                if b != a and mutex.clash(a, b, c):
                    g.add_edge(a, b)
            others.append(a)
    return g


def conflict_groups(windows: Sequence[Window], mutex: MutexTable) -> list[tuple[int, ...]]:
    """Independent groups of robot ids, each sorted, ordered by smallest id."""
    g = conflict_graph(windows, mutex)
    return sorted(tuple(sorted(c)) for c in nx.connected_components(g))
