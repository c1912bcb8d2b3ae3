"""Path legs of a robot's task: the cells and moves between two cells.

A leg is a small DAG of moves from a source node to a target node, each node
on a cell (:class:`Leg`):

- ``shortest`` policy: the union of all shortest paths (nodes are cells);
- ``slack K`` policy: every simple path at most ``K`` moves longer than the
  shortest that never reverses (no move straight back to the cell it came
  from), encoded acyclically (a node is a cell with the moves left, merged by
  acyclic-DFA minimisation, so equivalent nodes become one) so no robot can
  circle for ever.  With ``K = 0`` this gives the shortest-path DAG again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Hashable, Mapping

from ..semantics.model import OPPOSITE
from ..semantics.work import SLACK_NODE_LIMIT, SLACK_VISITED_LIMIT
from .free_grid import FreeGrid
from .grid import distances_to

if TYPE_CHECKING:
    import networkx as nx

# Past SLACK_NODE_LIMIT nodes a slack exploration gives up (it grows fast
# with K); from slack 4 on each node also holds the cells its path visited,
# and past SLACK_VISITED_LIMIT such cells in all it gives up too (long paths
# on a large grid).  A spec's legs are counted against these before any is
# searched (semantics.work).


class NoPath(Exception):
    """No path from ``source`` to ``target`` (or the slack search is too big)."""

    def __init__(self, source: int, target: int, reason: str = "") -> None:
        super().__init__(source, target, reason)
        self.source, self.target, self.reason = source, target, reason


@dataclass(frozen=True)
class Leg:
    """A DAG of moves from node ``source`` to node ``target``.

    ``nodes`` in order: by depth from the source, then cell, then first-seen
    order; ``cells[node]`` the cell of each node; ``edges`` the moves
    ``(node, node, direction)``.
    """

    nodes: tuple[Hashable, ...]
    cells: dict[Hashable, int]
    edges: tuple[tuple[Hashable, Hashable, str], ...]
    source: Hashable
    target: Hashable

    def cell(self, node: Hashable) -> int:
        return self.cells[node]

    def ordered_nodes(self) -> tuple[Hashable, ...]:
        return self.nodes

    @staticmethod
    def of_graph(graph: nx.DiGraph, source: Hashable, target: Hashable) -> Leg:
        """The leg of a DAG whose nodes carry ``cell`` and edges ``direction``."""
        import networkx as nx  # slack legs only: shortest ones come from FreeGrid

        depth = nx.single_source_shortest_path_length(graph, source)
        rank = {n: i for i, n in enumerate(graph.nodes)}
        cells = {n: graph.nodes[n]["cell"] for n in graph.nodes}
        nodes = sorted(graph.nodes, key=lambda n: (depth[n], cells[n], rank[n]))
        return Leg(tuple(nodes), cells, tuple(graph.edges(data="direction")), source, target)


def shortest_leg(grid: FreeGrid, source: int, target: int) -> Leg:
    """All shortest paths ``source -> target`` (nodes are the cells)."""
    found = grid.shortest_paths(source, target)
    if found is None:
        raise NoPath(source, target)
    levels, edges = found
    nodes = tuple(c for level in levels for c in level)
    return Leg(nodes, {c: c for c in nodes}, tuple(edges), source, target)


def slack_leg(graph: nx.DiGraph, source: int, target: int, slack: int, heading: str | None = None) -> Leg:
    """Simple, never-reversing paths at most ``slack`` moves over the shortest.

    ``heading`` is the direction the robot faces on arrival at ``source``
    (None: any), so the first move cannot reverse either.
    """
    if target not in graph:  # e.g. a goal blocked during a run
        raise NoPath(source, target)
    dist = distances_to(graph, target)
    if source not in graph or source not in dist:
        raise NoPath(source, target)
    if source == target:
        return Leg((0,), {0: source}, (), 0, 0)
    tree = _explore(graph, dist, source, target, dist[source] + slack, heading, slack >= 4)
    return _minimise(tree, target)


# The slack search's tree: its start node, each node's (direction, child) list,
# and each node's cell; a node is (cell, moves left, heading, visited cells or
# None), the target the single node "T".
_Tree = tuple[Hashable, dict, dict[Hashable, int]]


def _explore(
    graph: nx.DiGraph,
    dist: Mapping[int, int],
    source: int,
    target: int,
    budget: int,
    heading: str | None,
    track_visited: bool,
) -> _Tree:
    """Forward search over (cell, moves left, heading[, visited]) nodes.

    Returns ``(edges, cells)``: ``edges[node] = [(direction, node'), ...]`` and
    the cell of every node; the target is the single node ``"T"``.  Visited
    cells need tracking only from slack 4 on: a shorter detour cannot close a
    cycle in a grid without reversing.
    """
    start = (source, budget, heading, frozenset([source]) if track_visited else None)
    edges: dict = {}
    cells: dict[Hashable, int] = {start: source, "T": target}
    stack = [start]
    held = 0  # cells in the visited sets of the nodes made
    while stack:
        node = stack.pop()
        if node in edges:
            continue
        cell, left, facing, visited = node
        out = edges[node] = []
        for _, nxt, direction in sorted(graph.out_edges(cell, data="direction"), key=_by_dir):
            if facing is not None and direction == OPPOSITE[facing]:
                continue
            if dist.get(nxt, budget + 1) > left - 1 or (visited is not None and nxt in visited):
                continue
            if nxt == target:
                out.append((direction, "T"))
                continue
            seen = visited | {nxt} if visited is not None else None
            held += len(seen) if seen is not None else 0
            if held > SLACK_VISITED_LIMIT:
                raise NoPath(source, target, f"more than {SLACK_VISITED_LIMIT} cells in path states")
            child = (nxt, left - 1, direction, seen)
            cells[child] = nxt
            out.append((direction, child))
            stack.append(child)
        if len(edges) > SLACK_NODE_LIMIT:
            raise NoPath(source, target, f"more than {SLACK_NODE_LIMIT} path states")
    edges["T"] = []
    return start, edges, cells


def _by_dir(edge: tuple[int, int, str]) -> int:
    return ("north", "east", "south", "west").index(edge[2])


def _minimise(tree: _Tree, target: int) -> Leg:
    """Merge nodes with the same cell and the same continuations (bottom up).

    Nodes that cannot reach the target are dropped.
    """
    start, edges, cells = tree
    signature: dict = {}  # node -> class id, or None when it cannot reach T
    classes: dict = {}  # (cell, moves) -> class id
    order = _postorder(start, edges)
    for node in order:
        if node == "T":
            key: tuple = (cells[node], "T")
        else:
            moves = tuple((d, signature[child]) for d, child in edges[node] if signature[child] is not None)
            if not moves:
                signature[node] = None
                continue
            key = (cells[node], moves)
        signature[node] = classes.setdefault(key, len(classes))
    if signature.get(start) is None:
        raise NoPath(cells[start], target)
    import networkx as nx

    dag = nx.DiGraph()
    for (cell, _moves), cid in sorted(classes.items(), key=lambda kv: kv[1]):
        dag.add_node(cid, cell=cell)
    for (_cell, moves), cid in classes.items():
        if moves != "T":
            for direction, child in moves:
                dag.add_edge(cid, child, direction=direction)
    return Leg.of_graph(dag, signature[start], signature["T"])


def _postorder(start: Hashable, edges: dict) -> list:
    """Nodes of the acyclic ``edges`` graph, every node after its children."""
    order, done, stack = [], set(), [(start, False)]
    while stack:
        node, expanded = stack.pop()
        if expanded:
            order.append(node)
            continue
        if node in done:
            continue
        done.add(node)
        stack.append((node, True))
        for _, child in edges[node]:
            if child not in done:
                stack.append((child, False))
    return order
