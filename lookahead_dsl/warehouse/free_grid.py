"""The free cells of a warehouse as flat lists, for fast shortest paths.

A fleet of a thousand robots on a 161 x 63 map needs a thousand
shortest-path DAGs; :class:`FreeGrid` keeps the moves in lists indexed by
cell and searches only the cells that can lie on a shortest path (A* with
the Manhattan distance), so one DAG costs about as much as its own cells,
not the whole map.  :func:`lookahead_dsl.warehouse.grid.shortest_path_dag`
is the plain two-search form on a networkx graph.

>>> from lookahead_dsl.semantics.model import Warehouse, Rack
>>> grid = FreeGrid(Warehouse(3, 3, racks=(Rack(5),)))
>>> levels, edges = grid.shortest_paths(1, 9)
>>> levels
[[1], [2, 4], [3, 7], [6, 8], [9]]
>>> sorted(edges)[:2]
[(1, 2, 'east'), (1, 4, 'south')]
"""

from __future__ import annotations

from functools import lru_cache
from typing import Iterable

from ..semantics.model import Warehouse
from ..semantics.work import FlatMoves, depths_toward


class FreeGrid:
    """The moves between free cells (not racks, not blocked) of a warehouse.

    ``succ[c]`` / ``pred[c]``: the cells one move from / to cell ``c``
    (``()`` for walls); ``free[c]``: 1 for a free cell.
    """

    def __init__(self, warehouse: Warehouse, blocked: Iterable[int] = ()) -> None:
        moves = FlatMoves.of(warehouse, warehouse.walls(blocked))
        self.cols, self.free, self.succ, self.pred = moves.cols, moves.free, moves.succ, moves.pred
        self.row_of, self.col_of = moves.row_of, moves.col_of
        # The direction of a move by its step in cell numbers; north and
        # south last, so they win on a grid one column wide.
        self.direction = {1: "east", -1: "west", self.cols: "south", -self.cols: "north"}

    def __contains__(self, cell: object) -> bool:
        return isinstance(cell, int) and 0 < cell < len(self.free) and self.free[cell] == 1

    def entered_never(self, cell: int) -> FreeGrid:
        """A copy in which ``cell`` may be left but not entered (a cell
        blocked under a robot)."""
        copy = object.__new__(FreeGrid)
        copy.cols, copy.free, copy.succ, copy.direction = self.cols, self.free, list(self.succ), self.direction
        copy.row_of, copy.col_of = self.row_of, self.col_of
        for other in self.pred[cell]:
            copy.succ[other] = tuple(c for c in self.succ[other] if c != cell)
        copy.pred = list(self.pred)
        copy.pred[cell] = ()
        return copy

    def shortest_paths(self, source: int, target: int) -> tuple[list[list[int]], list[tuple[int, int, str]]] | None:
        """Every cell and move on a shortest path ``source -> target``, or None.

        ``levels[d]`` are the cells ``d`` moves from the source, in order;
        ``edges`` the moves ``(a, b, direction)``.  A move ``a -> b`` lies on
        a shortest path exactly when ``d(source, a) + 1 == d(source, b)`` and
        ``b`` lies on one, so a walk back from the target level by level
        finds them all.
        """
        if source not in self or target not in self:
            return None
        depth = self._depths_toward(source, target)
        if depth[target] == len(self.free):
            return None
        levels, edges = [[target]], []
        direction, pred = self.direction, self.pred
        for before in range(depth[target] - 1, -1, -1):
            found: dict[int, None] = {}
            for b in levels[-1]:
                for a in pred[b]:
                    if depth[a] == before:
                        edges.append((a, b, direction[b - a]))
                        found[a] = None
            levels.append(sorted(found))
        levels.reverse()
        return levels, edges

    def _depths_toward(self, source: int, target: int) -> list[int]:
        """Moves from ``source`` (``len(self.free)``: not searched), exact for
        every cell that can lie on a shortest path to ``target``
        (:func:`lookahead_dsl.semantics.work.depths_toward`, the search a
        spec's path work is counted with)."""
        return depths_toward(self, source, target)[0]


@lru_cache(maxsize=8)
def free_grid(warehouse: Warehouse, blocked: frozenset[int] = frozenset()) -> FreeGrid:
    """:class:`FreeGrid`, built once for each warehouse and set of blocked
    cells and shared (it is never changed)."""
    return FreeGrid(warehouse, blocked)
