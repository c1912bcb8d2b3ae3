"""The banker's test kept up to date: a completion order repaired after each move.

The banker's test (:mod:`.blocking`) asks whether the robots can finish one
at a time, each along its own model to delivery while the others wait where
they stand.  :class:`CompletionOrder` keeps a proof that they can: an order
of the robots that hold a cell, and for each a *witness*, a path of its
model to delivery that enters no cell held by a robot later in the order.
Robots that hold no cell (waiting, delivered) finish last and need only a
path around the obstacles.

A move of robot y into cell b changes the proof in few places: y's own
witness (unchanged when y moved along it), and the witnesses of robots
earlier in the order that pass b (found through an index cell -> robots
whose witness enters it).  A witness that meets b is repaired by a detour
around it that joins the old witness again (a short search, widened only as
far as needed).  When a repair fails, y is tried just before the first
robot that cannot avoid b; a pair that blocks each other (each needs the
other's cell) is a certain "no"; otherwise a greedy elimination walks the
order from the first robot concerned.  Finishing a robot only frees cells,
so the greedy elimination decides the test exactly: the answer is the
banker's test's, at a cost that follows the robots the move concerns rather
than the fleet.
"""

from __future__ import annotations

import heapq
from bisect import bisect_left, bisect_right
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Sequence

from .blocking import Completion
from .conflicts import MutexTable

Blocked = Callable[[int], bool]
# A detour search that has looked at this many states gives up: the move
# waits (the test errs on the safe side) instead of taking long.
DETOUR_STATES = 400


class _Witness:
    """A path of one robot's model from its state (``head``) to delivery, linked both ways."""

    __slots__ = ("head", "nxt", "prv", "at")

    def __init__(self, path: Sequence[int], cells: Sequence[int], guarded: frozenset[int]) -> None:
        self.head = path[0]
        self.nxt: dict[int, int] = dict(zip(path, path[1:]))
        self.prv: dict[int, int] = dict(zip(path[1:], path))
        self.at: dict[int, list[int]] = {}  # guarded cell -> the witness's states there, after its head
        for s in path[1:]:
            c = cells[s]
            if c in guarded:
                self.at.setdefault(c, []).append(s)

    def states(self) -> list[int]:
        out = [self.head]
        while out[-1] in self.nxt:
            out.append(self.nxt[out[-1]])
        return out


@dataclass(frozen=True)
class _Edit:
    """A new stretch of a witness: from ``start`` (the old head, a state on it, or
    a new head) through ``states`` to ``join`` (a later state of the old witness,
    or None: ``states`` end at delivery)."""

    start: int
    states: tuple[int, ...]
    join: int | None
    head: bool = False  # ``start`` becomes the head
    full: bool = False  # ``start`` and ``states`` are the whole new witness


@dataclass
class _Plan:
    """A tentative move that keeps a completion order, and how to apply it."""

    robot: int
    state: int
    holds: int | None  # the cell the robot holds after the move
    edits: dict[int, _Edit] = field(default_factory=dict)
    keys: dict[int, float] = field(default_factory=dict)  # new places in the order


class CompletionOrder:
    """A completion order for the committed state of every robot (see the module docstring)."""

    def __init__(self, models: Mapping[int, Any], mutex: MutexTable,
                 obstacles: frozenset[int] = frozenset(), walk_limit: int | None = None) -> None:
        self.models = models
        self.walk_limit = walk_limit if walk_limit is not None else len(models) + 1
        self.mutex = mutex
        self.obstacles = obstacles
        self.state: dict[int, int] = {}
        self.valid = False
        self.last_waits: frozenset[int] = frozenset()
        self._guarded = {r: mutex.cells_of(r, set(rm.cells)) for r, rm in models.items()}
        self._rank = {r: _ranks(rm.automaton.delta) for r, rm in models.items()}
        self._cuts = {r: _cuts(rm.automaton) for r, rm in models.items()}
        self._at: dict[int, dict[int, list[int]]] = {}
        self._clear()
        self.searches = 0
        self.walks = 0
        self.walk_sizes: list[tuple[int, bool]] = []

    def _clear(self) -> None:
        self.holds: dict[int, int] = {}  # robot -> the cell it holds
        self.occ: dict[int, list[int]] = {}  # cell -> robots holding it
        self.key: dict[int, float] = {}
        self.order: list[int] = []
        self.keys: list[float] = []
        self.wit: dict[int, _Witness] = {}
        self.uses: dict[int, set[int]] = {}  # cell -> holders whose witness enters it
        self._crowded = False

    # -- the proof ---------------------------------------------------------------

    def reset(self, states: Mapping[int, int]) -> bool:
        """A completion order for ``states`` from scratch (greedy elimination)."""
        self._clear()
        self.state = dict(states)
        pending = [r for r in sorted(states) if states[r] not in self.models[r].automaton.marked]
        for r in pending:
            c = self._cell_held(r, states[r])
            if c is not None:
                self.holds[r] = c
                self.occ.setdefault(c, []).append(r)
        holders = [r for r in pending if r in self.holds]
        order = self._greedy(holders)
        self.valid = order is not None
        if order is None:
            return False
        for r in pending:
            if r not in self.holds:
                path = self._search(r, states[r], self._obstacle)[0]
                if path is None:
                    self.valid = False
                    return False
                self.wit[r] = self._witness(r, path)
        for k, (r, path) in enumerate(order):
            self._place(r, float(k + 1))
            self.wit[r] = self._witness(r, path)
            self._index(r)
        return True

    def _greedy(self, robots: Sequence[int]) -> list[tuple[int, list[int]]] | None:
        """Eliminate ``robots`` one at a time, each avoiding those not yet eliminated."""
        remaining = set(robots)
        waiting: dict[int, set[int]] = {}  # robot -> cells in its way
        out: list[tuple[int, list[int]]] = []
        todo = list(robots)
        while todo:
            r = todo.pop(0)
            path, blockers = self._search(r, self.state[r], self._blocked_by(r, remaining.__contains__))
            if path is None:
                waiting[r] = blockers
                continue
            out.append((r, path))
            remaining.discard(r)
            freed = self.holds[r]
            woken = [w for w, cells in waiting.items() if freed in cells]
            for w in woken:
                del waiting[w]
            todo[:0] = sorted(woken)
        return None if waiting else out

    def _blocked_by(self, rid: int, keep: Callable[[int], bool], mover: int | None = None,
                    a: int | None = None, b: int | None = None) -> Blocked:
        """Cells held by robots ``keep`` accepts (``rid`` aside), with ``mover``
        moved from cell ``a`` to cell ``b``, and obstacles."""
        occ, obstacles = self.occ, self.obstacles
        clash = None if self.mutex.uniform else self.mutex.clash
        mover_blocks = mover is not None and mover != rid and keep(mover) and (
            clash is None or b is None or clash(rid, mover, b))

        def blocked(c: int) -> bool:
            if c == b and mover_blocks:
                return True
            hs = occ.get(c)
            if hs:
                for h in hs:
                    if h != rid and h != mover and keep(h) and (clash is None or clash(rid, h, c)):
                        return True
            return c in obstacles

        return blocked

    def _obstacle(self, c: int) -> bool:
        return c in self.obstacles

    # -- moves -----------------------------------------------------------------

    def check(self, rid: int, state: int) -> _Plan | None:
        """Does the state after robot ``rid`` moves to ``state`` pass?  A plan
        to :meth:`apply`, or None (the robots in the way: :attr:`last_waits`)."""
        self.last_waits = frozenset()
        if not self.valid:
            return None
        b = self._cell_held(rid, state)
        if b is None:
            return self._leave(rid, state)
        hs = self.occ.get(b, ())
        if any(h != rid and self.mutex.clash(rid, h, b) for h in hs):
            self.last_waits = frozenset(hs)
            return None  # two robots in one cell
        plan = _Plan(rid, state, b)
        a = self.holds.get(rid)
        ky = self.key.get(rid, self._after_last())
        key = self.key

        def later(r: int, k: float) -> Blocked:
            return self._blocked_by(r, lambda h: (ky if h == rid else key[h]) > k, rid, a, b)

        own = self._own_edit(rid, state, later(rid, ky))
        failing = []
        users = sorted((x for x in self.uses.get(b, ()) if x != rid and key[x] < ky
                        and self.mutex.clash(x, rid, b)), key=key.__getitem__)
        if users and own is not None:
            # cheapest first: the robots that would pass b finish after y instead
            after = self._after(rid, plan, own, users, ky)
            if after is not None:
                return after
            ahead = self._ahead_of(rid, plan, own, key[users[0]], a)
            if ahead is not None:
                return ahead
        for x in users:
            edit = self._detour(x, (b,), later(x, key[x]))[0]
            if edit is None:
                failing.append(x)
            else:
                plan.edits[x] = edit
        if own is not None and not failing:
            plan.edits[rid] = own
            if rid not in key:
                plan.keys[rid] = ky
            return plan
        return self._harder(plan, a, own, failing, ky)

    def _after(self, rid: int, plan: _Plan, own: _Edit, users: list[int], ky: float) -> _Plan | None:
        """Move the robots that must now follow y (the users of its new cell,
        and every robot before y that must finish after one of them) to just
        after y, keeping their order; None when that would put y after one of
        them (its witness enters one of their cells)."""
        key, uses, holds = self.key, self.uses, self.holds
        clash = None if self.mutex.uniform else self.mutex.clash
        group = set(users)
        todo = list(users)
        while todo:
            f = todo.pop()
            c = holds[f]
            for z in uses.get(c, ()):
                if z != rid and z not in group and key[z] < ky and (clash is None or clash(z, f, c)):
                    group.add(z)
                    todo.append(z)
        ahead = self._edited(rid, own)
        cells = self.models[rid].cells
        mine = {cells[t] for t in ahead[1:]}
        if any(holds[f] in mine and (clash is None or clash(rid, f, holds[f])) for f in group):
            return None
        i = bisect_right(self.keys, ky)
        while i < len(self.keys) and self.order[i] in group:
            i += 1
        high = self.keys[i] if i < len(self.keys) else ky + len(group) + 1.0
        step = (high - ky) / (len(group) + 1)
        for j, f in enumerate(sorted(group, key=key.__getitem__)):
            plan.keys[f] = ky + step * (j + 1)
        plan.edits[rid] = own
        if rid not in key:
            plan.keys[rid] = ky
        return plan

    def _ahead_of(self, rid: int, plan: _Plan, own: _Edit, k: float, a: int | None) -> _Plan | None:
        """The plan with y placed just before key ``k`` when its witness after
        the move enters no cell held from ``k`` on (else None)."""
        key, occ, clash = self.key, self.occ, self.mutex.clash
        cells = self.models[rid].cells
        uniform = self.mutex.uniform
        for t in self._edited(rid, own)[1:]:
            c = cells[t]
            for h in occ.get(c, ()):
                if h != rid and key[h] >= k and (uniform or clash(rid, h, c)):
                    return None
            if c in self.obstacles:
                return None
        i = bisect_left(self.keys, k)
        low = self.keys[i - 1] if i else k - 1.0
        plan.edits[rid] = own
        plan.keys[rid] = (low + k) / 2
        return plan

    def _harder(self, plan: _Plan, a: int | None, own, failing: list[int], ky: float) -> _Plan | None:
        rid, b = plan.robot, plan.holds
        assert b is not None
        if failing:
            first = failing[0]
            kf = self.key[first]
            key = self.key
            before = self._own_edit(rid, plan.state,
                                    self._blocked_by(rid, lambda h: h != rid and key[h] >= kf, rid, a, b),
                                    verify=True)
            if before is not None:  # y finishes just before the first robot that needs b
                plan.edits = {x: e for x, e in plan.edits.items() if key[x] < kf}
                plan.edits[rid] = before
                plan.keys[rid] = self._key_before(first)
                return plan
            if self._mutual(first, rid, plan.state, b):
                self.last_waits = frozenset({first})
                return None
        return self._walk(plan, a, ky, failing)

    def _mutual(self, x: int, y: int, ystate: int, b: int) -> bool:
        """x cannot pass y's new cell and y cannot pass x's cell: a certain deadlock."""
        cx = self.holds[x]
        if not self.mutex.clash(x, y, cx):
            return False
        if not self._must_pass(x, self.state[x], b):
            alone = self._search(x, self.state[x], lambda c: c == b or c in self.obstacles)[0]
            if alone is not None:
                return False
        if self._must_pass(y, ystate, cx):
            return True
        return self._search(y, ystate, lambda c: c == cx or c in self.obstacles)[0] is None

    def _must_pass(self, rid: int, state: int, cell: int) -> bool:
        """Every way of ``rid`` from ``state`` to delivery enters ``cell``."""
        cuts = self._cuts[rid]
        if not cuts:
            return False
        rm = self.models[rid]
        rank = self._rank[rid]
        return any(s in cuts and rank[s] > rank[state] for s in self._states_at(rid, cell))

    def _states_at(self, rid: int, cell: int) -> list[int]:
        got = self._at.get(rid)
        if got is None:
            got = self._at[rid] = {}
            for s, c in enumerate(self.models[rid].cells):
                got.setdefault(c, []).append(s)
        return got.get(cell, [])

    def _walk(self, plan: _Plan, a: int | None, ky: float, failing: list[int]) -> _Plan | None:
        """Greedy elimination in the order from the first robot the move concerns,
        visiting only the robots it concerns (:class:`_Walk`)."""
        self.walks += 1
        low_key = min([self.key[x] for x in failing] + [ky])
        plan.edits = {x: e for x, e in plan.edits.items() if self.key[x] < low_key}
        walk = _Walk(self, plan, a, ky, low_key)
        ok = walk.run()
        self.walk_sizes.append((walk.visited, ok))
        if not ok:
            if failing:
                self.last_waits = frozenset(failing[:1])
            else:
                cells = walk.deferred.get(plan.robot, set())
                self.last_waits = frozenset({h for c in cells for h in walk.holders(c)} - {plan.robot})
            return None
        for z, k in walk.new_keys().items():
            plan.keys[z] = k
        for z, _, edit in walk.done:
            if edit is not None:
                plan.edits[z] = edit
        if plan.robot not in self.key and plan.robot not in plan.keys:
            plan.keys[plan.robot] = ky
        return plan

    def _leave(self, rid: int, state: int) -> _Plan | None:
        """A move onto no held cell (the delivery): it only frees a cell."""
        plan = _Plan(rid, state, None)
        edit = self._own_edit(rid, state, self._obstacle)
        if edit is None:
            return None
        plan.edits[rid] = edit
        return plan

    def _own_edit(self, rid: int, state: int, blocked: Blocked, verify: bool = False) -> _Edit | None:
        """The mover's witness from its new state: the old one when it moved
        along it, else a way from ``state`` that joins it again; ``verify``:
        check the kept part against ``blocked`` too (a new place in the order)."""
        w = self.wit.get(rid)
        edit = None
        if w is not None and w.nxt.get(w.head) == state:
            edit = _Edit(state, (), None, head=True)  # advance along the witness
        elif w is not None:
            rank = self._rank[rid]
            r0 = rank[state]
            path = self._bfs(rid, state, blocked, lambda t: t in w.prv and rank[t] > r0, set(), set())
            if path is not None:
                edit = _Edit(state, tuple(path[1:-1]), path[-1], head=True)
        if edit is not None and verify:
            cells = self.models[rid].cells
            if any(blocked(cells[t]) for t in self._edited(rid, edit)[1:]):
                edit = None
        if edit is None and (w is None or verify):
            path = self._search(rid, state, blocked)[0]
            return None if path is None else _Edit(state, tuple(path[1:]), None, head=True, full=True)
        return edit

    def _edited(self, rid: int, e: _Edit) -> list[int]:
        """The states of ``rid``'s witness after a head edit, from the new head."""
        out = [e.start, *e.states]
        if e.full:
            return out
        w = self.wit[rid]
        s = e.join if e.join is not None else w.nxt.get(e.start)
        if e.join is None:
            s = w.nxt.get(e.start)
        while s is not None:
            out.append(s)
            s = w.nxt.get(s)
        return out

    def _detour(self, rid: int, cells: Iterable[int], blocked: Blocked) -> tuple[_Edit | None, set[int]]:
        """A repair of ``rid``'s witness around the states in ``cells``: a way
        from the state before the first of them to a state after the last,
        widened backwards as needed (None: no way at all; the cells met)."""
        w = self.wit[rid]
        bad = [s for c in cells for s in w.at.get(c, ())]
        met: set[int] = set()
        if not bad:
            return _Edit(w.head, (), None), met  # nothing to repair: a no-op edit
        cuts = self._cuts[rid]
        for s in bad:
            if s in cuts:  # every way to delivery passes it
                met.add(self.models[rid].cells[s])
                return None, met
        rank = self._rank[rid]
        last = max(rank[s] for s in bad)
        p = w.prv[min(bad, key=rank.__getitem__)]
        dead: set[int] = set()
        target = lambda t: t in w.prv and rank[t] > last  # noqa: E731
        while True:
            path = self._bfs(rid, p, blocked, target, dead, met)
            if path is not None:
                return _Edit(p, tuple(path[1:-1]), path[-1]), met
            if p == w.head:
                return None, met
            p = w.prv[p]

    def apply(self, plan: _Plan) -> None:
        """Make the plan's move the committed state."""
        rid = plan.robot
        old = self.holds.pop(rid, None)
        if old is not None:
            self.occ[old].remove(rid)
            if not self.occ[old]:
                del self.occ[old]
        was_holder = rid in self.key
        self.state[rid] = plan.state
        if plan.holds is not None:
            self.holds[rid] = plan.holds
            self.occ.setdefault(plan.holds, []).append(rid)
        for r, k in plan.keys.items():
            self._unplace(r)
            self._place(r, k)
        for r, e in plan.edits.items():
            self._apply_edit(r, e)
        if plan.holds is None:
            self._unplace(rid)
            if was_holder:
                self._unindex(rid)
            if plan.state in self.models[rid].automaton.marked:
                self.wit.pop(rid, None)
        elif not was_holder:
            self._index(rid)
        if self._crowded:
            self._renumber()

    def move(self, rid: int, state: int) -> bool:
        """Check and apply; False (nothing changed) when the state after would fail."""
        plan = self.check(rid, state)
        if plan is None:
            return False
        self.apply(plan)
        return True

    # -- witnesses ---------------------------------------------------------------

    def _witness(self, rid: int, path: Sequence[int]) -> _Witness:
        return _Witness(path, self.models[rid].cells, self._guarded[rid])

    def _index(self, rid: int) -> None:
        for c in self.wit[rid].at:
            self.uses.setdefault(c, set()).add(rid)

    def _unindex(self, rid: int) -> None:
        w = self.wit.get(rid)
        for c in w.at if w is not None else ():
            users = self.uses.get(c)
            if users is not None:
                users.discard(rid)
                if not users:
                    del self.uses[c]

    def _apply_edit(self, rid: int, e: _Edit) -> None:
        w = self.wit.get(rid)
        indexed = rid in self.key
        if w is None or e.full:
            if w is not None and indexed:
                self._unindex(rid)
            self.wit[rid] = self._witness(rid, (e.start,) + e.states)
            if indexed:
                self._index(rid)
            return
        cells, guarded = self.models[rid].cells, self._guarded[rid]
        if e.head and e.join is None:  # advance along the witness
            t = w.nxt.pop(w.head)
            del w.prv[t]
            w.head = t
            self._uncount(rid, w, t, cells[t], guarded, indexed)
            return
        if not e.head and e.join is None:
            return  # nothing to repair
        s = w.head if e.head else e.start
        assert e.join is not None
        while s != e.join:  # drop the old stretch up to the join
            t = w.nxt.pop(s)
            del w.prv[t]
            if t != e.join:
                self._uncount(rid, w, t, cells[t], guarded, indexed)
            s = t
        if e.head:
            w.head = e.start
        self._link(rid, w, e.start, e.states, e.join, cells, guarded, indexed)

    def _link(self, rid, w: _Witness, start: int, states: tuple[int, ...], join: int | None,
              cells, guarded, indexed) -> None:
        prev = start
        for s in states + ((join,) if join is not None else ()):
            w.nxt[prev] = s
            w.prv[s] = prev
            if s != join:
                c = cells[s]
                if c in guarded:
                    here = w.at.get(c)
                    if here is None:
                        w.at[c] = [s]
                        if indexed:
                            self.uses.setdefault(c, set()).add(rid)
                    else:
                        here.append(s)
            prev = s

    def _uncount(self, rid: int, w: _Witness, s: int, c: int, guarded, indexed: bool) -> None:
        if c not in guarded:
            return
        here = w.at[c]
        here.remove(s)
        if here:
            return
        del w.at[c]
        if indexed:
            users = self.uses.get(c)
            if users is not None:
                users.discard(rid)
                if not users:
                    del self.uses[c]

    def _search(self, rid: int, start: int, blocked: Blocked) -> tuple[list[int] | None, set[int]]:
        """A path of ``rid``'s model from ``start`` to delivery avoiding
        ``blocked`` cells, and the blocked cells it met."""
        marked = self.models[rid].automaton.marked
        if start in marked:
            return [start], set()
        met: set[int] = set()
        w = self.wit.get(rid)
        return self._dfs(rid, start, blocked, marked.__contains__, set(), met,
                         w.nxt if w is not None else None), met

    def _bfs(self, rid: int, start: int, blocked: Blocked, target: Callable[[int], bool], seen: set[int],
             met: set[int]) -> list[int] | None:
        """Breadth first from ``start`` to the nearest ``target`` state (a
        detour joins the witness again as soon as it can); states already in
        ``seen`` lead nowhere.  Gives up (None) past :data:`DETOUR_STATES`."""
        self.searches += 1
        rm = self.models[rid]
        delta, cells = rm.automaton.delta, rm.cells
        parent = {start: start}
        frontier = [start]
        seen.add(start)
        while frontier:
            nxt = []
            for u in frontier:
                for t in delta[u].values():
                    if t in seen:
                        continue
                    seen.add(t)
                    c = cells[t]
                    if blocked(c):
                        met.add(c)
                        continue
                    parent[t] = u
                    if target(t):
                        path = [t]
                        while path[-1] != start:
                            path.append(parent[path[-1]])
                        return path[::-1]
                    nxt.append(t)
            if len(parent) > DETOUR_STATES:
                return None
            frontier = nxt
        return None

    def _dfs(self, rid: int, start: int, blocked: Blocked, target: Callable[[int], bool], dead: set[int],
             met: set[int], prefer: Mapping[int, int] | None) -> list[int] | None:
        """Depth first from ``start`` to a ``target`` state, along ``prefer``
        where it can; states found to lead nowhere go into ``dead``."""
        self.searches += 1
        rm = self.models[rid]
        delta, cells = rm.automaton.delta, rm.cells
        prefer = prefer or {}
        path = [start]
        options = [_successors(delta[start], prefer.get(start))]
        while options:
            top = options[-1]
            if not top:
                options.pop()
                dead.add(path.pop())
                continue
            t = top.pop()
            if t in dead:
                continue
            c = cells[t]
            if blocked(c):
                met.add(c)
                dead.add(t)
                continue
            path.append(t)
            if target(t):
                return path
            options.append(_successors(delta[t], prefer.get(t)))
        return None

    # -- bookkeeping -------------------------------------------------------------

    def _cell_held(self, rid: int, state: int) -> int | None:
        rm = self.models[rid]
        if state in rm.automaton.marked:
            return None
        c = rm.cells[state]
        return c if c in self._guarded[rid] else None

    def _after_last(self) -> float:
        return (self.keys[-1] if self.keys else 0.0) + 1.0

    def _key_before(self, rid: int) -> float:
        i = bisect_left(self.keys, self.key[rid])
        low = self.keys[i - 1] if i else self.key[rid] - 1.0
        return (low + self.key[rid]) / 2

    def _place(self, rid: int, k: float) -> None:
        i = bisect_right(self.keys, k)
        if (i and k - self.keys[i - 1] < 1e-9) or (i < len(self.keys) and self.keys[i] - k < 1e-9):
            self._crowded = True
        self.keys.insert(i, k)
        self.order.insert(i, rid)
        self.key[rid] = k

    def _unplace(self, rid: int) -> None:
        k = self.key.pop(rid, None)
        if k is None:
            return
        i = bisect_left(self.keys, k)
        while self.order[i] != rid:
            i += 1
        del self.keys[i]
        del self.order[i]

    def _renumber(self) -> None:
        self._crowded = False
        self.keys = [float(k + 1) for k in range(len(self.order))]
        self.key = dict(zip(self.order, self.keys))

    # -- answers -----------------------------------------------------------------

    def witness(self, rid: int) -> list[int]:
        """Robot ``rid``'s witness, from its state to delivery (empty once delivered)."""
        w = self.wit.get(rid)
        return w.states() if w is not None else []

    def completion(self) -> Completion:
        """The order as a :class:`~.blocking.Completion` (robots in the
        order, then those holding no cell, and the first move)."""
        if not self.valid:
            return Completion(None, None)
        rest = sorted(r for r, s in self.state.items()
                      if r not in self.key and s not in self.models[r].automaton.marked)
        order = tuple(self.order) + tuple(rest)
        for r in order:
            label = self.next_move(r)
            if label is not None:
                return Completion(order, (r, label))
        return Completion(order, None)

    def next_move(self, rid: int) -> int | None:
        """The first event of ``rid``'s witness (None at delivery)."""
        w = self.wit.get(rid)
        t = w.nxt.get(w.head) if w is not None else None
        if t is None:
            return None
        for lab, u in self.models[rid].automaton.delta[w.head].items():
            if u == t:
                return lab
        raise ValueError(f"robot {rid}'s witness leaves its model at state {w.head}")


def _ranks(delta: Sequence[Mapping[int, int]]) -> Sequence[int] | range:
    """A topological rank of an acyclic model's states (moves go up in rank):
    the state numbers themselves when every move goes to a higher one."""
    n = len(delta)
    if all(t > s for s, d in enumerate(delta) for t in d.values()):
        return range(n)
    indeg = [0] * n
    for d in delta:
        for t in d.values():
            indeg[t] += 1
    todo = [s for s in range(n) if indeg[s] == 0]
    rank = [0] * n
    k = 0
    while todo:
        s = todo.pop()
        rank[s] = k
        k += 1
        for t in delta[s].values():
            indeg[t] -= 1
            if indeg[t] == 0:
                todo.append(t)
    return rank


def _cuts(g: Any) -> frozenset[int]:
    """States every way from the initial state to delivery passes: in a
    model whose moves all go one level deeper, the states alone at their level."""
    if g.initial is None:
        return frozenset()
    depth = {g.initial: 0}
    todo = [g.initial]
    for s in todo:
        for t in g.delta[s].values():
            if t not in depth:
                depth[t] = depth[s] + 1
                todo.append(t)
    count: dict[int, int] = {}
    for s, d in depth.items():
        for t in g.delta[s].values():
            if depth[t] != d + 1:
                return frozenset()
        count[d] = count.get(d, 0) + 1
    return frozenset(s for s, d in depth.items() if count[d] == 1)


def _successors(d: Mapping[int, int], preferred: int | None) -> list[int]:
    """Successors to try, the preferred one last (popped first)."""
    out = list(d.values())
    if preferred is not None and len(out) > 1:
        out.remove(preferred)
        out.append(preferred)
    return out


class _Walk:
    """The greedy elimination of :meth:`CompletionOrder._walk`.

    Robots finish in the order, from key ``low`` on.  A robot nothing new is
    in the way of finishes as before and is not even visited; the robots
    visited, in key order, are those that may have to change: the mover, the
    robots whose witness enters the mover's new cell or the cell of a robot
    that had to wait (deferred), and the robots holding a cell a deferred
    robot waits for.  A deferred robot tries again when such a cell is freed
    and then finishes right there (a new key)."""

    def __init__(self, order: CompletionOrder, plan: _Plan, a: int | None, ky: float, low: float) -> None:
        self.o = order
        self.plan = plan
        self.a = a
        self.ky = ky
        self.current = low
        self.deferred: dict[int, set[int]] = {}  # robot -> cells in its way
        self.finished: set[int] = set()
        self.done: list[tuple[int, float | None, _Edit | None]] = []  # (robot, finished after key, edit)
        self._heap: list[tuple[float, int]] = []
        self._queued: set[int] = set()
        self.visited = 0

    def run(self) -> bool:
        p, o = self.plan, self.o
        b = p.holds
        assert b is not None
        self._push(p.robot)
        for x in o.uses.get(b, ()):
            if x != p.robot and self.low_or_more(x) and o.key[x] < self.ky:
                self._push(x)
        passed = False
        while self._heap:
            k, z = heapq.heappop(self._heap)
            self.visited += 1
            if self.visited > self.o.walk_limit:
                return False
            self.current = k
            passed = passed or z == p.robot
            self.finish(z)
            if passed and not self.deferred:
                return True
        return not self.deferred and passed

    def low_or_more(self, r: int) -> bool:
        return self.key_of(r) >= self.current

    def key_of(self, r: int) -> float:
        return self.ky if r == self.plan.robot else self.o.key[r]

    def _push(self, r: int) -> None:
        if r in self._queued or r in self.finished or r in self.deferred:
            return
        k = self.key_of(r)
        if k < self.current:
            return  # it has finished already, as before
        self._queued.add(r)
        heapq.heappush(self._heap, (k, r))

    def remaining(self, h: int) -> bool:
        if h in self.deferred:
            return True
        if h in self.finished:
            return False
        return self.key_of(h) > self.current or (h in self._queued and self.key_of(h) == self.current)

    def holders(self, c: int) -> list[int]:
        p = self.plan
        hs = [h for h in self.o.occ.get(c, []) if h != p.robot]
        return hs + [p.robot] if c == p.holds else hs

    def cell_of(self, rid: int) -> int | None:
        return self.plan.holds if rid == self.plan.robot else self.o.holds.get(rid)

    def blocked(self, rid: int) -> Blocked:
        p = self.plan
        return self.o._blocked_by(rid, self.remaining, p.robot, self.a, p.holds)

    def finish(self, z: int) -> None:
        """z's way past the robots still remaining: its witness if nothing new
        is in its way, a repair, or z waits (deferred)."""
        self._queued.discard(z)
        o, p = self.o, self.plan
        if z == p.robot:
            edit = o._own_edit(z, p.state, self.blocked(z))
            if edit is None or self._own_crosses(edit):
                path, met = o._search(z, p.state, self.blocked(z))
                if path is None:
                    self._defer(z, met)
                    return
                edit = _Edit(p.state, tuple(path[1:]), None, head=True, full=True)
            self._eliminate(z, None, edit)
            return
        new = [c for c in self._new_cells(z) if c in o.wit[z].at]
        if not new:
            self._eliminate(z, None, None)
            return
        edit, met = o._detour(z, new, self.blocked(z))
        if edit is None:
            self._defer(z, met)
        else:
            self._eliminate(z, None, edit)

    def _defer(self, z: int, met: set[int]) -> None:
        """z waits: the holders of the cells in its way are visited, and so are
        the robots whose witness enters z's cell (z is now after them)."""
        self.deferred[z] = met
        for c in met:
            for h in self.holders(c):
                self._push(h)
        c = self.cell_of(z)
        for x in self.o.uses.get(c, ()) if c is not None else ():
            self._push(x)

    def _new_cells(self, z: int) -> list[int]:
        """Cells that were not in z's way before and are now: the mover's new
        cell while it remains, and the cells of deferred robots."""
        p = self.plan
        out = [self.cell_of(d) for d in self.deferred]
        if p.robot != z and p.robot not in self.deferred and self.remaining(p.robot):
            out.append(p.holds)
        clash = self.o.mutex.clash
        return [c for c in out if c is not None and clash(z, self._holder(c), c)]

    def _holder(self, c: int) -> int:
        hs = self.holders(c)
        return hs[-1] if hs else -1

    def _own_crosses(self, edit: _Edit) -> bool:
        """The mover's witness was checked against no one when it held no cell."""
        p, o = self.plan, self.o
        cells = o.models[p.robot].cells
        blocked = self.blocked(p.robot)
        return any(blocked(cells[s]) for s in o._edited(p.robot, edit)[1:])

    def _eliminate(self, z: int, k: float | None, edit: _Edit | None) -> None:
        """z finishes (at its own place, or at ``k``); robots that were waiting
        for its cell try again, and finish right after it when they can."""
        self.done.append((z, k, edit))
        self.finished.add(z)
        freed = [self.cell_of(z)]
        while freed:
            c = freed.pop()
            for w in sorted(w for w, cells in self.deferred.items() if c in cells):
                if w not in self.deferred:
                    continue
                state = self.plan.state if w == self.plan.robot else self.o.state[w]
                path, met = self.o._search(w, state, self.blocked(w))
                if path is None:
                    self.deferred[w] = met
                    for cell in met:
                        for h in self.holders(cell):
                            self._push(h)
                    continue
                del self.deferred[w]
                self.done.append((w, self.current, _Edit(state, tuple(path[1:]), None, head=True, full=True)))
                self.finished.add(w)
                freed.append(self.cell_of(w))

    def new_keys(self) -> dict[int, float]:
        """Keys for the robots that finished after a robot of the order (woken
        deferred ones), spread between that robot's key and the next one."""
        keys = self.o.keys
        after: dict[float, list[int]] = {}
        for r, k, _ in self.done:
            if k is not None:
                after.setdefault(k, []).append(r)
        out = {}
        for k, robots in after.items():
            i = bisect_right(keys, k)
            high = keys[i] if i < len(keys) else k + 1.0
            if self.plan.robot not in self.o.key and self.ky > k:
                high = min(high, self.ky)
            step = (high - k) / (len(robots) + 1)
            for j, r in enumerate(robots):
                out[r] = k + step * (j + 1)
        return out
