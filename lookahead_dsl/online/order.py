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

from bisect import bisect_left, bisect_right
from typing import Callable, Iterable, Mapping, Sequence

from .blocking import Completion
from .conflicts import MutexTable
from .order_walk import _Walk
from .order_witness import WitnessBook
from .robot import RobotAutomaton
from .witness import Blocked, _cuts, _Edit, _Plan, _ranks, _Witness

AVOIDS_KEPT = 100_000  # answers of CompletionOrder._avoids kept at most


class CompletionOrder(WitnessBook):
    """A completion order for the committed state of every robot (see the module docstring)."""

    def __init__(
        self,
        models: Mapping[int, RobotAutomaton],
        mutex: MutexTable,
        obstacles: frozenset[int] = frozenset(),
        walk_limit: int | None = None,
    ) -> None:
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
        self._cut_at = {r: _by_cell(self._cuts[r], rm.cells) for r, rm in models.items()}
        # the cuts a search may stop at: on every way to delivery when that is one state
        self._ahead = {
            r: _by_rank(self._cuts[r] if len(rm.automaton.marked) == 1 else (), self._rank[r])
            for r, rm in models.items()
        }
        self._avoid: dict[tuple[int, int, int, frozenset[int]], bool] = {}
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

    def _blocked_by(
        self,
        rid: int,
        keep: Callable[[int], bool],
        mover: int | None = None,
        a: int | None = None,
        b: int | None = None,
    ) -> Blocked:
        """Cells held by robots ``keep`` accepts (``rid`` aside), with ``mover``
        moved from cell ``a`` to cell ``b``, and obstacles."""
        occ, obstacles = self.occ, self.obstacles
        clash = None if self.mutex.uniform else self.mutex.clash
        mover_blocks = (
            mover is not None and mover != rid and keep(mover) and (clash is None or b is None or clash(rid, mover, b))
        )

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
        users = sorted(
            (x for x in self.uses.get(b, ()) if x != rid and key[x] < ky and self.mutex.clash(x, rid, b)),
            key=key.__getitem__,
        )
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
                # what follows needs only the first robot that cannot pass b
                # (users are in key order; edits from its key on are dropped)
                failing.append(x)
                break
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

    def _harder(self, plan: _Plan, a: int | None, own: _Edit | None, failing: list[int], ky: float) -> _Plan | None:
        rid, b = plan.robot, plan.holds
        assert b is not None
        if failing:
            first = failing[0]
            kf = self.key[first]
            key = self.key
            before = self._own_edit(
                rid, plan.state, self._blocked_by(rid, lambda h: h != rid and key[h] >= kf, rid, a, b), verify=True
            )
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
        if not self._must_pass(x, self.state[x], b) and self._avoids(x, self.state[x], b):
            return False
        if self._must_pass(y, ystate, cx):
            return True
        return not self._avoids(y, ystate, cx)

    def _avoids(self, rid: int, state: int, cell: int) -> bool:
        """``rid`` has a way from ``state`` to delivery that does not enter
        ``cell`` (the obstacles aside, no robot counted): fixed by the model
        and the obstacles, so kept (up to :data:`AVOIDS_KEPT` answers)."""
        key = (rid, state, cell, self.obstacles)
        got = self._avoid.get(key)
        if got is None:
            if len(self._avoid) >= AVOIDS_KEPT:
                self._avoid.clear()
            got = self._avoid[key] = self._search(rid, state, lambda c: c == cell or c in self.obstacles)[0] is not None
        return got

    def _must_pass(self, rid: int, state: int, cell: int) -> bool:
        """Every way of ``rid`` from ``state`` to delivery enters ``cell``."""
        rank = self._rank[rid]
        return any(rank[s] > rank[state] for s in self._cut_at[rid].get(cell, ()))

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
            path = self._bfs(rid, state, blocked, w.prv, r0, set(), set())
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
        delta = self.models[rid].automaton.delta
        while True:
            if dead.issuperset(delta[p].values()):  # every way on from p was searched already
                dead.add(p)
                self.searches += 1
            else:
                path = self._bfs(rid, p, blocked, w.prv, last, dead, met)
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
        rest = sorted(
            r for r, s in self.state.items() if r not in self.key and s not in self.models[r].automaton.marked
        )
        order = tuple(self.order) + tuple(rest)
        for r in order:
            label = self.next_move(r)
            if label is not None:
                return Completion(order, (r, label))
        return Completion(order, None)

    def next_move(self, rid: int) -> int | None:
        """The first event of ``rid``'s witness (None at delivery)."""
        w = self.wit.get(rid)
        if w is None:
            return None
        t = w.nxt.get(w.head)
        if t is None:
            return None
        for lab, u in self.models[rid].automaton.delta[w.head].items():
            if u == t:
                return lab
        raise ValueError(f"robot {rid}'s witness leaves its model at state {w.head}")


def _by_cell(states: Iterable[int], cells: Sequence[int]) -> dict[int, list[int]]:
    """``states`` by their cell."""
    out: dict[int, list[int]] = {}
    for s in sorted(states):
        out.setdefault(cells[s], []).append(s)
    return out


def _by_rank(states: Iterable[int], rank: Sequence[int]) -> tuple[list[int], list[int]]:
    """``states`` in rank order: (their ranks, the states)."""
    out = sorted(states, key=rank.__getitem__)
    return [rank[s] for s in out], out
