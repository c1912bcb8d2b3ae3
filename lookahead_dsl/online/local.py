"""The ``local`` reading: one local supervisor per mutual-exclusion cell.

Local modular supervisory control (de Queiroz and Cury, 2000) applied to the
lookahead plant.  The spec K(q) of the ``window`` reading is the conjunction
of one constraint per cell c: "no two robots that clash at c are both in c"
(and "no robot in c" when c is an obstacle).  The local plant of c's
constraint is the product of the windows of the robots whose windows reach
c, usually two to four robots; its local supervisor SUP_c(q) is synthesized
like a group's (:func:`~.product.window_product`, :func:`~.synthesis.supervise`)
with K_c(q) for the spec.  gamma(q) is the conjunction: a controllable event
of robot r is enabled when every local supervisor that holds r enables it;
uncontrollable events are enabled when the plant allows them.

The monolithic SUP(q) lies inside every SUP_c(q), so the local gamma(q)
contains the ``window`` reading's; the two are equal when the local
supervisors are nonconflicting (their product is nonblocking).  An empty
SUP_c(q) disables the events of its own robots only.

Two exact reductions keep the local products small:

- for c's supervisor, a window state from which c can no longer be reached
  is one "free" state (per breadth-first level): what the robot does there
  is no concern of c's constraint, and every window state reaches a pending
  state (optimistic attitude; the conservative one keeps whole windows);
- the outcome depends only on the shape of the reduced windows (which
  states are in c, which are pending, the edges and their controllability),
  not on where in the warehouse they lie, so outcomes are cached by shape.

:class:`LocalTable` keeps every robot's window and every cell's outcome for
one global state; after an event only the cells of the moving robot's old
and new windows are looked at again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Iterator, Mapping, Sequence

from ..semantics.model import Mutex
from ..semantics.options import Attitude
from .cell_supervisor import CellShape, cell_outcome, cell_shape, closed_form_applies, free_states
from .conflicts import MutexTable
from .product import horizon_product, window_product
from .synthesis import supervise
from .window import Window, WindowCache

# Outcomes kept by shape; past this many the cache starts afresh.
_OUTCOMES = 200_000
_LABELS = 1 << 12  # label space of one robot in a synthetic local product


@dataclass(frozen=True)
class LocalOutcome:
    """SUP_c(q) of one cell, by robot position in the cell's key.

    ``enabled[i]``: indices of the root edges of robot i's window that the
    local supervisor enables (controllable ones; uncontrollable edges are
    always allowed by the plant)."""

    size: int
    enabled: tuple[frozenset[int], ...]

    @property
    def empty(self) -> bool:
        return self.size == 0


@dataclass(frozen=True)
class LocalSupervisor:
    """The local supervisor of one cell at the table's state."""

    cell: int
    robots: tuple[int, ...]  # in key order
    outcome: LocalOutcome

    @property
    def size(self) -> int:
        return self.outcome.size

    def allowed(self, rid: int) -> frozenset[int]:
        return self.outcome.enabled[self.robots.index(rid)]


class Shapes:
    """Interned window shapes relative to a cell, and outcomes by shape."""

    def __init__(self, attitude: Attitude, reading: str = "window") -> None:
        self.attitude = attitude
        self.reading = reading
        # optimistic window reading: shapes are reduced, and SUP_c has a closed
        # form (.cell_supervisor) where every event is controllable
        self.reduce = attitude == "optimistic" and reading == "window"
        self._facts: dict[int, CellShape | None] = {}
        self._ids: dict[tuple, int] = {}
        self._shapes: list[tuple] = []
        self._outcomes: dict[tuple, LocalOutcome] = {}
        self.computed = 0  # outcomes synthesized (cache misses)

    def shape(self, w: Window, cell: int, unc: frozenset[int]) -> int:
        """The id of ``w``'s shape relative to ``cell`` (reduced when optimistic);
        ``unc``: the robot's uncontrollable events.  Kept on the window
        (``w.memo``), since windows come from a per-robot cache."""
        key = (self, cell, unc)
        got = w.memo.get(key)
        if got is None:
            got = w.memo[key] = self.shape_of(_signature(w, cell, self.reduce, unc))
        return got

    def shape_of(self, sig: tuple) -> int:
        """The id of a shape signature (interned)."""
        got = self._ids.get(sig)
        if got is None:
            got = self._ids[sig] = len(self._shapes)
            self._shapes.append(sig)
        return got

    def outcome(
        self, shapes: tuple[int, ...], obstacle: bool, clashes: tuple[tuple[int, int], ...] | None, n: int
    ) -> LocalOutcome:
        """SUP_c for robots of these shapes (in this order); ``clashes``: the
        pairs of positions that may not share the cell (None: every pair)."""
        key = (shapes, obstacle, clashes, n)
        got = self._outcomes.get(key)
        if got is None:
            if len(self._outcomes) >= _OUTCOMES:
                self._outcomes.clear()
            got = self._outcomes[key] = self._synthesize(shapes, obstacle, clashes, n)
            self.computed += 1
        return got

    def _synthesize(
        self, shapes: tuple[int, ...], obstacle: bool, clashes: tuple[tuple[int, int], ...] | None, n: int
    ) -> LocalOutcome:
        closed = self.reduce and (obstacle or clashes is None)
        facts = [self._cell_shape(s) for s in shapes] if closed else []
        if closed and all(f is not None for f in facts):
            return LocalOutcome(*cell_outcome([f for f in facts if f is not None], obstacle))
        return self.synthesize(shapes, obstacle, clashes, n)

    def _cell_shape(self, s: int) -> CellShape | None:
        if s not in self._facts:
            sig = self._shapes[s]
            self._facts[s] = cell_shape(sig) if closed_form_applies(sig) else None
        return self._facts[s]

    def synthesize(
        self, shapes: tuple[int, ...], obstacle: bool, clashes: tuple[tuple[int, int], ...] | None, n: int
    ) -> LocalOutcome:
        """SUP_c by the product and the synthesis, never the closed form."""
        windows = [_synthetic_window(i, self._shapes[s]) for i, s in enumerate(shapes)]
        unc = frozenset(lab for w in windows for sc in w.succ for lab, _ in sc if lab & 1)
        if clashes is None:
            mutex = MutexTable((Mutex(),), {0})
        else:
            mutex = MutexTable(tuple(Mutex(robots=frozenset(p)) for p in clashes) or (Mutex(robots=frozenset()),), {0})
        blocked = frozenset({1}) if obstacle else frozenset()
        if self.reading == "horizon":
            p = horizon_product(windows, mutex, self.attitude, n, unc, blocked)
        else:
            p = window_product(windows, mutex, self.attitude, unc, blocked)
        sup = supervise(p, unc)
        enabled = tuple(
            frozenset((lab % _LABELS) >> 1 for lab in sup.enabled if lab // _LABELS == i and not lab & 1)
            for i in range(len(shapes))
        )
        return LocalOutcome(sup.size, enabled)


def _signature(w: Window, cell: int, reduce: bool, unc: frozenset[int]) -> tuple:
    """``w`` relative to ``cell``: per kept state (in c, pending, marked, edges),
    an edge being (target, uncontrollable) with target < 0 for "free at level -t-1"."""
    n = w.size
    if reduce:
        reach = [c == cell for c in w.cells]
        changed = True
        while changed:  # states are in discovery order, so one pass mostly settles it
            changed = False
            for u in range(n - 1, -1, -1):
                if not reach[u]:
                    for _, v in w.succ[u]:
                        if reach[v]:
                            reach[u] = changed = True
                            break
        kept = [u for u in range(n) if reach[u]]
    else:
        kept = list(range(n))
    index = {u: i for i, u in enumerate(kept)}
    term = w.terminal
    out = []
    for u in kept:
        edges = tuple((index[v] if v in index else -w.level[v] - 1, lab in unc) for lab, v in w.succ[u])
        out.append((w.cells[u] == cell, term[u], w.marked[u], edges))
    return tuple(out)


def _synthetic_window(i: int, sig: tuple) -> Window:
    """A window of robot ``i`` from a shape: cell 1 is the constrained cell,
    0 any other; free states follow the kept ones, one per level."""
    free = free_states(sig)
    base = i * _LABELS
    succ, cells, term, marked = [], [], [], []
    for at_c, pending, mark, edges in sig:
        # labels: distinct per state, odd when uncontrollable
        succ.append(tuple((base + 2 * j + u, t if t >= 0 else free[t]) for j, (t, u) in enumerate(edges)))
        cells.append(1 if at_c else 0)
        term.append(pending)
        marked.append(mark)
    for _ in free:
        succ.append(())
        cells.append(0)
        term.append(True)
        marked.append(False)
    size = len(succ)
    level = [0] * size
    for u, sc in enumerate(succ):
        for _, v in sc:
            if level[v] == 0 and v != 0:
                level[v] = level[u] + 1
    graded = all(level[v] == level[u] + 1 for u, sc in enumerate(succ) for _, v in sc)
    return Window(
        robot=i,
        depth=0,
        states=tuple(range(size)),
        succ=tuple(succ),
        cells=tuple(cells),
        marked=tuple(marked),
        exact=tuple(term),
        dead_end=tuple(False for _ in succ),
        level=tuple(level),
        graded=graded,
    )


class LocalTable:
    """Every robot's window and every cell's local supervisor at one global state.

    ``caches[r]`` gives robot r's windows; ``unc[r]`` its uncontrollable
    events.  :meth:`move` applies one robot's event and returns the robots
    whose enabled events may have changed (the holders of the cells of its
    old and new windows); :meth:`reset` starts from any state.
    """

    def __init__(
        self,
        ids: Sequence[int],
        caches: Mapping[int, WindowCache],
        unc: Mapping[int, frozenset[int]],
        mutex: MutexTable,
        obstacles: frozenset[int],
        shapes: Shapes,
        n: int,
    ) -> None:
        self.ids = tuple(ids)
        self.caches = caches
        self.unc = unc
        self.mutex = mutex
        self.obstacles = obstacles
        self.shapes = shapes
        self.n = n
        self.state: tuple[int, ...] | None = None
        self.windows: dict[int, Window] = {}
        self.cells_of: dict[int, frozenset[int]] = {}  # constrained cells of each window
        self.holders: dict[int, set[int]] = {}
        self._local: dict[int, LocalSupervisor] = {}
        self._ok: dict[int, frozenset[int]] = {}  # each robot's enabled events (see :attr:`allowed`)
        self._dirty: set[int] = set()  # cells whose local supervisor is out of date
        self._stale: set[int] = set()  # robots whose enabled events are out of date
        self._pos = {r: k for k, r in enumerate(self.ids)}
        self._after: dict[tuple[int, tuple[tuple[int, int], ...]], frozenset[int]] = {}
        self.hidden: set[int] = set()  # robots in no local supervisor (:meth:`hide`)
        self._view = _Allowed(self)

    @property
    def local(self) -> dict[int, LocalSupervisor]:
        """Every cell's local supervisor (all brought up to date)."""
        self._flush(list(self._dirty))
        return self._local

    @property
    def allowed(self) -> Mapping[int, frozenset[int]]:
        """Each robot's enabled events: gamma(q), computed when first read after a move."""
        return self._view

    def allowed_of(self, rid: int) -> frozenset[int]:
        if rid in self._stale:
            self._fresh(rid)
            self._ok[rid] = self._allowed(rid)
            self._stale.discard(rid)
        return self._ok[rid]

    def _fresh(self, rid: int) -> None:
        """Bring the local supervisors that hold ``rid`` up to date."""
        self._flush(self.cells_of[rid] & self._dirty)

    def _flush(self, cells: Iterable[int]) -> None:
        """Bring the local supervisors of ``cells`` up to date."""
        for c in cells:
            if c in self._dirty:
                self._dirty.discard(c)
                self._refresh(c)

    # -- building and moving ---------------------------------------------------

    def reset(self, state: Sequence[int]) -> None:
        """Every robot's window at ``state``, every robot shown (:meth:`hide`)."""
        self.state = tuple(state)
        self.hidden.clear()
        self._after.clear()
        self.holders.clear()
        self._local.clear()
        self._dirty.clear()
        self._stale.clear()
        for r, s in zip(self.ids, self.state):
            self.cells_of[r] = self._set_window(r, self.caches[r].get(s, self.n))
            for c in self.cells_of[r]:
                self.holders.setdefault(c, set()).add(r)
        for c in list(self.holders):
            self._refresh(c)
        for r in self.ids:
            self._ok[r] = self._allowed(r)

    def sync(self, state: Sequence[int]) -> set[int]:
        """Bring the table to ``state``; the robots whose enabled events may differ."""
        state = tuple(state)
        if self.state is None or len(state) != len(self.state) or self.hidden:
            self.reset(state)
            return set(self.ids)
        changed = [(r, s) for r, s, t in zip(self.ids, state, self.state) if s != t]
        if len(changed) * 8 > len(self.ids) + 8:
            self.reset(state)
            return set(self.ids)
        affected: set[int] = set()
        for r, s in changed:
            affected |= self.move(r, s)
        return affected

    def move(self, rid: int, s: int) -> set[int]:
        """Robot ``rid`` is now in state ``s``."""
        assert self.state is not None, "reset() first"
        old = self.cells_of[rid]
        new = self._set_window(rid, self.caches[rid].get(s, self.n))
        k = self._pos[rid]
        self.state = self.state[:k] + (s,) + self.state[k + 1 :]
        return self._recell(rid, frozenset() if rid in self.hidden else new, old | new)

    def hide(self, rid: int) -> set[int]:
        """Robot ``rid`` leaves every local supervisor (a robot waiting
        outside for ``admit K``, :mod:`.admit`): its window holds no cell
        until :meth:`show`, and its own events are those of its window.
        The robots whose enabled events may have changed."""
        if rid in self.hidden:
            return set()
        self.hidden.add(rid)
        return self._recell(rid, frozenset(), self.cells_of[rid])

    def show(self, rid: int) -> set[int]:
        """Robot ``rid`` back in the local supervisors of its window's cells
        (undoes :meth:`hide`); the robots whose enabled events may have changed."""
        if rid not in self.hidden:
            return set()
        self.hidden.discard(rid)
        cells = self._set_window(rid, self.windows[rid])
        return self._recell(rid, cells, cells)

    def _recell(self, rid: int, new: frozenset[int], refresh: frozenset[int]) -> set[int]:
        """Robot ``rid``'s window now holds ``new``: the holders brought up to
        date, the local supervisors of ``refresh`` and the enabled events of
        their holders marked out of date (computed when next read)."""
        self._after.clear()
        old = self.cells_of[rid]
        self.cells_of[rid] = new
        for c in old - new:
            self.holders[c].discard(rid)
        for c in new - old:
            self.holders.setdefault(c, set()).add(rid)
        affected = {rid}
        for c in refresh:
            self._dirty.add(c)
            affected |= self.holders.get(c, set())
        self._stale |= affected
        return affected

    def _set_window(self, rid: int, w: Window) -> frozenset[int]:
        """Robot ``rid``'s window is ``w``; the cells it holds."""
        self.windows[rid] = w
        guarded = w.guarded if w.guarded is not None else self.mutex.cells_of(rid, w.cells)
        return guarded | (self.obstacles & frozenset(w.cells)) if self.obstacles else guarded

    def _refresh(self, c: int) -> None:
        holders = self.holders.get(c)
        if not holders or (len(holders) < 2 and c not in self.obstacles):
            self._local.pop(c, None)
            if holders is not None and not holders:
                del self.holders[c]
            return
        self._local[c] = self.supervisor_at(c, {r: self.windows[r] for r in holders})

    def supervisor_at(self, c: int, windows: Mapping[int, Window]) -> LocalSupervisor:
        """c's local supervisor over robots with these windows."""
        uniform = self.mutex.uniform
        entries = sorted((self.shapes.shape(w, c, self.unc[r]), r) for r, w in windows.items())
        robots = tuple(r for _, r in entries)
        clashes = (
            None
            if uniform
            else tuple(
                (i, j)
                for i in range(len(robots))
                for j in range(i + 1, len(robots))
                if self.mutex.clash(robots[i], robots[j], c)
            )
        )
        outcome = self.shapes.outcome(tuple(s for s, _ in entries), c in self.obstacles, clashes, self.n)
        return LocalSupervisor(c, robots, outcome)

    # -- answers ---------------------------------------------------------------

    def _allowed(
        self,
        rid: int,
        local: Mapping[int, LocalSupervisor] | None = None,
        window: Window | None = None,
        cells: Iterable[int] | None = None,
    ) -> frozenset[int]:
        local = self._local if local is None else local
        w = window or self.windows[rid]
        edges = set(range(len(w.succ[0])))
        for c in cells if cells is not None else self.cells_of[rid]:
            sup = local.get(c)
            if sup is not None:
                edges &= sup.allowed(rid)
                if not edges:
                    break
        unc = self.unc[rid]
        return frozenset(lab for j, (lab, _) in enumerate(w.succ[0]) if j in edges or lab in unc)

    def supervisors_of(self, rid: int) -> list[LocalSupervisor]:
        """The local supervisors that hold ``rid``, by cell."""
        self._fresh(rid)
        return [self._local[c] for c in sorted(self.cells_of[rid]) if c in self._local]

    def allowed_after(self, rid: int, others: Mapping[int, int]) -> frozenset[int]:
        """Robot ``rid``'s enabled events once the robots in ``others`` (id ->
        new state, ``rid`` not among them) have moved; nothing is changed.
        Answers are kept until the table next changes (the pair rule asks
        the same question for each of a robot's candidate moves)."""
        key = (rid, tuple(sorted(others.items())))
        got = self._after.get(key)
        if got is None:
            got = self._after[key] = self.compute_after(rid, others)
        return got

    def compute_after(self, rid: int, others: Mapping[int, int]) -> frozenset[int]:
        """:meth:`allowed_after` computed afresh."""
        moved = {r: self.caches[r].get(s, self.n) for r, s in others.items()}
        self._fresh(rid)
        local: dict[int, LocalSupervisor] = {}
        for c in self.cells_of[rid]:
            holders = set(self.holders.get(c, ()))
            touched = False
            for r, w in moved.items():
                had = r in holders
                has = c in (w.guarded if w.guarded is not None else self.mutex.cells_of(r, w.cells)) or (
                    c in self.obstacles and c in w.cells
                )
                if had or has:
                    touched = True
                    holders.discard(r)
                    if has:
                        holders.add(r)
            if not touched:
                if c in self._local:
                    local[c] = self._local[c]
                continue
            if len(holders) >= 2 or (holders and c in self.obstacles):
                windows = {r: moved.get(r) or self.windows[r] for r in holders}
                local[c] = self.supervisor_at(c, windows)
        return self._allowed(rid, local)


class _Allowed(Mapping[int, frozenset[int]]):
    """:attr:`LocalTable.allowed`: each robot's enabled events, read through the table."""

    def __init__(self, table: LocalTable) -> None:
        self.table = table

    def __getitem__(self, rid: int) -> frozenset[int]:
        return self.table.allowed_of(rid)

    def __iter__(self) -> Iterator[int]:
        return iter(self.table.ids)

    def __len__(self) -> int:
        return len(self.table.ids)
