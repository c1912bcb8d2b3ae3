"""A small directed graph for the grid and its path legs.

The warehouse needs little of a graph library: nodes and edges with a few
attributes, in the order they were added, their successors and predecessors,
and breadth-first distances.  :class:`MoveGraph` offers that part of
networkx's ``DiGraph`` interface under the same names (``add_edge``,
``successors``, ``edges(data=...)``, ``edges[a, b]``, ``nodes[n]``) and keeps
nodes and edges in the same order, so what is built from it does not change;
``networkx.DiGraph(list(g.edges))`` gives the networkx graph (the tests check
paths with it).  Importing networkx costs more than a whole ``check`` of the
case study otherwise takes.

>>> g = MoveGraph()
>>> g.add_edge(1, 2, direction="east")
>>> g.add_edge(2, 3, direction="east")
>>> list(g.edges(data="direction")), g.edges[1, 2]["direction"], g.distances_from(1)
([(1, 2, 'east'), (2, 3, 'east')], 'east', {1: 0, 2: 1, 3: 2})
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable, Iterable, Iterator
from typing import Any

Attributes = dict[str, Any]


class MoveGraph:
    """Nodes with attributes, and directed edges with attributes."""

    def __init__(self) -> None:
        self._node: dict[Hashable, Attributes] = {}
        self._succ: dict[Hashable, dict[Hashable, Attributes]] = {}
        self._pred: dict[Hashable, dict[Hashable, Attributes]] = {}

    def add_node(self, node: Hashable, **attributes: Any) -> None:
        if node not in self._node:
            self._succ[node], self._pred[node], self._node[node] = {}, {}, {}
        self._node[node].update(attributes)

    def add_nodes_from(self, nodes: Iterable[Hashable]) -> None:
        for node in nodes:
            self.add_node(node)

    def add_edge(self, source: Hashable, target: Hashable, **attributes: Any) -> None:
        self.add_node(source)
        self.add_node(target)
        data = self._succ[source].get(target, {})
        data.update(attributes)
        self._succ[source][target] = self._pred[target][source] = data

    def remove_edges_from(self, edges: Iterable[tuple[Hashable, Hashable]]) -> None:
        for source, target in edges:
            if target in self._succ.get(source, {}):
                del self._succ[source][target]
                del self._pred[target][source]

    def __contains__(self, node: object) -> bool:
        try:
            return node in self._node
        except TypeError:  # an unhashable thing is no node
            return False

    def __iter__(self) -> Iterator[Hashable]:
        return iter(self._node)

    def __len__(self) -> int:
        return len(self._node)

    @property
    def nodes(self) -> dict[Hashable, Attributes]:
        """Node -> its attributes, in the order the nodes were added (read only)."""
        return self._node

    @property
    def edges(self) -> Edges:
        return Edges(self._succ)

    def successors(self, node: Hashable) -> Iterator[Hashable]:
        return iter(self._succ[node])

    def predecessors(self, node: Hashable) -> Iterator[Hashable]:
        return iter(self._pred[node])

    def in_edges(self, node: Hashable) -> list[tuple[Hashable, Hashable]]:
        return [(source, node) for source in self._pred[node]]

    def out_edges(self, node: Hashable, data: str) -> list[tuple[Hashable, Hashable, Any]]:
        return [(node, target, d.get(data)) for target, d in self._succ[node].items()]

    def distances_from(self, source: Hashable) -> dict[Hashable, int]:
        """Moves from ``source`` to every node it reaches (breadth first)."""
        dist = {source: 0}
        queue = deque([source])
        while queue:
            node = queue.popleft()
            for nxt in self._succ[node]:
                if nxt not in dist:
                    dist[nxt] = dist[node] + 1
                    queue.append(nxt)
        return dist


class Edges:
    """The edges of a :class:`MoveGraph`: ``(a, b)`` pairs when iterated,
    ``edges(data=NAME)`` for ``(a, b, value)``, ``edges[a, b]`` for the attributes."""

    def __init__(self, succ: dict[Hashable, dict[Hashable, Attributes]]) -> None:
        self._succ = succ

    def __iter__(self) -> Iterator[tuple[Hashable, Hashable]]:
        return ((a, b) for a, targets in self._succ.items() for b in targets)

    def __call__(self, data: str) -> Iterator[tuple[Hashable, Hashable, Any]]:
        return ((a, b, d.get(data)) for a, targets in self._succ.items() for b, d in targets.items())

    def __getitem__(self, edge: tuple[Hashable, Hashable]) -> Attributes:
        return self._succ[edge[0]][edge[1]]

    def __len__(self) -> int:
        return sum(len(targets) for targets in self._succ.values())
