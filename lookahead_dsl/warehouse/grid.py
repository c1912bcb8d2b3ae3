"""The grid graph of a warehouse: which moves a robot may make.

Cells ``1 .. rows*cols`` are numbered row-major (the paper's Fig. 3).  A move
goes north, east, south or west to an adjacent cell.  Racks (storage cells)
and blocked cells are never part of the free graph; a robot passes only
through its own item's rack, entered from the rack's entry side and left by
the opposite side (see :func:`rack_passage`).

>>> from lookahead_dsl.semantics.model import Warehouse, Rack
>>> w = Warehouse(3, 3, racks=(Rack(5),))
>>> g = grid_graph(w)
>>> sorted(g.successors(2)), g.edges[2, 3]["direction"]
([1, 3], 'east')
>>> rack_passage(w, 5)
(2, 'south', 8)
"""

from __future__ import annotations

from collections import deque
from functools import lru_cache
from typing import TYPE_CHECKING, Iterable

from ..semantics.model import Warehouse

if TYPE_CHECKING:
    import networkx as nx


def grid_graph(warehouse: Warehouse, blocked: Iterable[int] = ()) -> nx.DiGraph:
    """The directed graph of free cells; each edge carries its ``direction``.

    Both directions of every move are present (a robot may drive either way
    along an aisle), except against a one-way lane.  Racks and blocked cells
    (the warehouse's and ``blocked``) are left out.
    """
    import networkx as nx  # only where a graph is built: `check` of a shortest-path spec needs none

    walls = warehouse.walls(blocked)
    cells = warehouse.free_cells(walls)
    g = nx.DiGraph()
    g.add_nodes_from(cells)
    for cell in cells:
        for direction, other in warehouse.free_moves(cell, walls):
            g.add_edge(cell, other, direction=direction)
    return g


@lru_cache(maxsize=8)
def free_graph(warehouse: Warehouse, blocked: frozenset[int] = frozenset()) -> nx.DiGraph:
    """:func:`grid_graph`, built once for each warehouse and set of blocked
    cells and shared: it is frozen (copy it with ``nx.DiGraph(g)`` to change it)."""
    import networkx as nx

    return nx.freeze(grid_graph(warehouse, blocked))


def rack_passage(warehouse: Warehouse, item: int) -> tuple[int | None, str, int | None]:
    """``(entry_cell, direction, exit_cell)`` for passing through rack ``item``
    (:meth:`Warehouse.rack_passage <lookahead_dsl.semantics.model.Warehouse.rack_passage>`)."""
    return warehouse.rack_passage(item)


def distances_to(graph: nx.DiGraph, target: int) -> dict[int, int]:
    """Moves from every cell that can reach ``target`` (BFS on reversed edges)."""
    dist = {target: 0}
    queue = deque([target])
    while queue:
        cell = queue.popleft()
        d = dist[cell] + 1
        for prev in graph.predecessors(cell):
            if prev not in dist:
                dist[prev] = d
                queue.append(prev)
    return dist


def shortest_path_dag(graph: nx.DiGraph, source: int, target: int) -> nx.DiGraph | None:
    """The union of all shortest paths ``source -> target`` as a DAG, or None.

    An edge ``a -> b`` lies on a shortest path exactly when
    ``d(source, a) + 1 + d(b, target) == d(source, target)``; two BFS runs
    find them all without enumerating paths.
    """
    import networkx as nx

    if source not in graph or target not in graph:
        return None
    to_target = distances_to(graph, target)
    if source not in to_target:
        return None
    from_source = nx.single_source_shortest_path_length(graph, source)
    length = to_target[source]
    dag = nx.DiGraph()
    dag.add_node(source)
    for a, b, direction in graph.edges(data="direction"):
        if a in from_source and b in to_target and from_source[a] + 1 + to_target[b] == length:
            dag.add_edge(a, b, direction=direction)
    return dag
