"""The lookahead plant G(q) of a group of robots, built on the fly with K(q) inside it.

Product states are tuples of window-local states (one per robot of the
group).  Exploration starts at q (all locals 0) and never expands a state
where the robots overfill a zone of the mutex rules (two robots in one cell,
or more than a zone's capacity) or a robot stands on an obstacle: those are the states
K(q) removes, so only the edges into them matter (an uncontrollable edge into
one makes its source bad at once; a controllable one is simply disabled).

Marking, by reading and attitude (docs/design.md, docs/online.md):

- ``window``: G(q) is the product of the windows.  A state is pending when
  every robot is at an exact-N state, a dead end of its window or a marker
  state.  Optimistic marks pending states; conservative removes the pending
  states that are not true marker states, and marks the true ones.
- ``horizon``: G(q) = f^N(product, q).  A state is pending when some string
  of exactly N events reaches it.  Optimistic marks pending states and true
  marker states; conservative removes the pending ones that are not true
  markers (f^(N-1)).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

from ..semantics.options import Attitude
from .conflicts import MutexTable
from .window import Window

# Which product states an exploration may add (a state is a tuple of window-local states).
Allow = Callable[[tuple[int, ...]], bool]


@dataclass
class Product:
    """G(q) restricted to the states of K(q), plus what was cut away."""

    robots: tuple[int, ...]
    windows: tuple[Window, ...]
    states: list[tuple[int, ...]]
    succ: list[list[tuple[int, int]]]  # (label, target index), targets inside K(q)
    marked: list[bool]
    bad: set[int]  # an uncontrollable event leads to a state outside K(q)
    collisions: dict[int, set[tuple[int, int]]] = field(default_factory=dict)
    obstacle_hits: dict[int, set[int]] = field(default_factory=dict)
    topological: bool = True  # every edge goes to a later index
    crowded: dict[int, set[int]] = field(default_factory=dict)  # entry cell -> robots over a zone's capacity

    @property
    def size(self) -> int:
        return len(self.states)


class _Explorer:
    """Shared state of one product exploration."""

    def __init__(
        self, windows: Sequence[Window], mutex: MutexTable, uncontrollable: frozenset[int], obstacles: frozenset[int]
    ) -> None:
        self.windows = tuple(windows)
        self.robots = tuple(w.robot for w in windows)
        self.mutex = mutex
        self.unc = uncontrollable
        self.obstacles = obstacles
        self.index: dict[tuple[int, ...], int] = {}
        self.states: list[tuple[int, ...]] = []
        self.succ: list[list[tuple[int, int]]] = []
        self.bad: set[int] = set()
        self.collisions: dict[int, set[tuple[int, int]]] = {}
        self.obstacle_hits: dict[int, set[int]] = {}
        self.crowded: dict[int, set[int]] = {}

    def root(self) -> bool:
        """Add q; False (and q marked bad) when q itself is outside K(q)."""
        t = tuple(0 for _ in self.windows)
        self.add(t)
        cells = [w.cells[0] for w in self.windows]
        for k, c in enumerate(cells):
            rest = cells[:k] + [-1] + cells[k + 1 :]
            if self.blocked_move(t, rest, k, c):
                self.bad.add(0)
                return False
        return True

    def add(self, t: tuple[int, ...]) -> int:
        i = self.index.get(t)
        if i is None:
            i = self.index[t] = len(self.states)
            self.states.append(t)
            self.succ.append([])
        return i

    def blocked_move(self, t: tuple[int, ...], cells: list[int], k: int, cell: int) -> bool:
        """Does robot k entering ``cell`` from state ``t`` leave K(q)?  Records why."""
        if cell in self.obstacles:
            self.obstacle_hits.setdefault(cell, set()).add(self.robots[k])
            return True
        mx = self.mutex
        if mx.uniform:
            if cell in mx.exempt or cell not in cells:
                return False
            others = [i for i, c in enumerate(cells) if c == cell and i != k]
        else:
            crowd = set(
                mx.crowds(
                    self.robots[k],
                    cell,
                    ((r, c) for i, (r, c) in enumerate(zip(self.robots, cells)) if i != k and c >= 0),
                )
            )
            others = [i for i, r in enumerate(self.robots) if r in crowd]
        if not others:
            return False
        same = [i for i in others if cells[i] == cell]
        if len(same) < len(others):  # a zone over its capacity, not only a shared cell
            self.crowded.setdefault(cell, set()).update(self.robots[i] for i in others + [k])
        if same:
            pairs = self.collisions.setdefault(cell, set())
            for i in same:
                a, b = sorted((self.robots[k], self.robots[i]))
                pairs.add((a, b))
        return True

    def expand(self, i: int, allow: Allow) -> list[int]:
        """Add the edges of state ``i``; ``allow(t)`` filters targets (None: drop)."""
        t = self.states[i]
        ws = self.windows
        cells = [w.cells[x] for w, x in zip(ws, t)]
        new = []
        out = self.succ[i]
        for k, w in enumerate(ws):
            for label, j in w.succ[t[k]]:
                if self.blocked_move(t, cells, k, w.cells[j]):
                    if label in self.unc:
                        self.bad.add(i)
                    continue
                u = t[:k] + (j,) + t[k + 1 :]
                if not allow(u):
                    continue
                before = len(self.states)
                v = self.add(u)
                out.append((label, v))
                if v == before:
                    new.append(v)
        return new

    def product(self, marked: list[bool], topological: bool) -> Product:
        return Product(
            self.robots,
            self.windows,
            self.states,
            self.succ,
            marked,
            self.bad,
            self.collisions,
            self.obstacle_hits,
            topological,
            self.crowded,
        )


def _all(flags: Sequence[Sequence[bool]], t: tuple[int, ...]) -> bool:
    return all(f[x] for f, x in zip(flags, t))


def window_product(
    windows: Sequence[Window],
    mutex: MutexTable,
    attitude: Attitude,
    uncontrollable: frozenset[int] = frozenset(),
    obstacles: frozenset[int] = frozenset(),
) -> Product:
    """G(q) and K(q) for the ``window`` reading: the product of the windows."""
    ex = _Explorer(windows, mutex, uncontrollable, obstacles)
    terminal = [w.terminal for w in windows]
    true_mark = [w.marked for w in windows]
    if attitude == "optimistic":
        allow = lambda u: True  # noqa: E731
    else:
        allow = lambda u: not _all(terminal, u) or _all(true_mark, u)  # noqa: E731
    i = 0 if ex.root() else 1
    while i < len(ex.states):
        ex.expand(i, allow)
        i += 1
    pend = terminal if attitude == "optimistic" else true_mark
    marked = [_all(pend, t) for t in ex.states]
    graded = all(w.graded for w in windows)
    return ex.product(marked, graded)


def horizon_product(
    windows: Sequence[Window],
    mutex: MutexTable,
    attitude: Attitude,
    n: int,
    uncontrollable: frozenset[int] = frozenset(),
    obstacles: frozenset[int] = frozenset(),
) -> Product:
    """G(q) and K(q) for the ``horizon`` reading: f^N of the product at q.

    ``windows`` must have depth >= n.  With graded windows a state's depth is
    the sum of its components' levels; otherwise strings are counted layer by
    layer.
    """
    ex = _Explorer(windows, mutex, uncontrollable, obstacles)
    true_mark = [w.marked for w in windows]
    if all(w.graded for w in windows):
        # every move raises the depth by one, so breadth-first order is by depth
        depth = [0]
        last = n if attitude == "optimistic" else n - 1
        allow_deep = (
            (lambda u: True)
            if attitude == "optimistic"
            # noqa: E731
            else (lambda u: _all(true_mark, u))
        )
        i = 0 if ex.root() else 1
        if i:
            depth.append(0)
        while i < len(ex.states):
            d = depth[i]
            if d < n:
                allow = (lambda u: True) if d + 1 <= last else allow_deep  # noqa: E731
                ex.expand(i, allow)
                depth.extend([d + 1] * (len(ex.states) - len(depth)))
            i += 1
        exact = [d == n for d in depth]
        return _horizon_marks(ex, exact, true_mark, attitude, True)
    return _horizon_layered(ex, n, true_mark, attitude)


def _horizon_layered(ex: _Explorer, n: int, true_mark: Sequence[Sequence[bool]], attitude: Attitude) -> Product:
    """Horizon exploration for windows whose paths differ in length."""
    layer = {0} if ex.root() else set()
    expanded: set[int] = set()
    for _ in range(n):
        nxt: set[int] = set()
        for i in sorted(layer):
            if i not in expanded:
                expanded.add(i)
                ex.expand(i, lambda u: True)
            nxt.update(v for _, v in ex.succ[i])
        layer = nxt
    exact_states = layer
    for i in range(len(ex.states)):  # f^N keeps every edge between its states
        if i not in expanded:
            ex.expand(i, lambda u: u in ex.index)
    exact = [i in exact_states for i in range(len(ex.states))]
    if attitude == "conservative":
        exact, ex = _drop_pending(ex, exact, true_mark)
    return _horizon_marks(ex, exact, true_mark, attitude, False)


def _drop_pending(
    ex: _Explorer, exact: list[bool], true_mark: Sequence[Sequence[bool]]
) -> tuple[list[bool], _Explorer]:
    """Remove exact-N states that are not true markers (conservative horizon)."""
    keep = [not e or _all(true_mark, t) for e, t in zip(exact, ex.states)]
    remap: dict[int, int] = {}
    for i, k in enumerate(keep):
        if k:
            remap[i] = len(remap)
    new = _Explorer(ex.windows, ex.mutex, ex.unc, ex.obstacles)
    new.collisions, new.obstacle_hits, new.crowded = ex.collisions, ex.obstacle_hits, ex.crowded
    for i, k in enumerate(keep):
        if k:
            new.add(ex.states[i])
    for i, k in enumerate(keep):
        if k:
            new.succ[remap[i]] = [(lab, remap[v]) for lab, v in ex.succ[i] if v in remap]
    new.bad = {remap[i] for i in ex.bad if i in remap}
    return [False] * len(new.states), new


def _horizon_marks(
    ex: _Explorer, exact: list[bool], true_mark: Sequence[Sequence[bool]], attitude: Attitude, topological: bool
) -> Product:
    if attitude == "optimistic":
        marked = [e or _all(true_mark, t) for e, t in zip(exact, ex.states)]
    else:
        marked = [_all(true_mark, t) for t in ex.states]
    return ex.product(marked, topological)
