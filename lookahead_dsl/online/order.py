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
whose witness enters it).  Those are repaired by a new search each.  When a
repair fails, y is tried just before the first robot that cannot avoid b;
a pair that blocks each other (each needs the other's cell) is a certain
"no"; otherwise a greedy elimination walks the order from the first robot
concerned.  Finishing a robot only frees cells, so the greedy elimination
decides the test exactly: the answer is the banker's test's, at a cost that
follows the robots the move concerns rather than the fleet.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Sequence

from .blocking import Completion
from .conflicts import MutexTable

Blocked = Callable[[int], bool]


@dataclass
class _Plan:
    """A tentative move that keeps a completion order, and how to apply it."""

    robot: int
    state: int
    holds: int | None  # the cell the robot holds after the move
    paths: dict[int, list[int]] = field(default_factory=dict)  # new witnesses
    keys: dict[int, float] = field(default_factory=dict)  # new places in the order
    waits_on: frozenset[int] = frozenset()  # when it fails: the robots in the way


class CompletionOrder:
    """A completion order for the committed state of every robot (see the module docstring)."""

    def __init__(self, models: Mapping[int, Any], mutex: MutexTable,
                 obstacles: frozenset[int] = frozenset()) -> None:
        self.models = models
        self.mutex = mutex
        self.obstacles = obstacles
        self.state: dict[int, int] = {}
        self.valid = False
        self._guarded = {r: mutex.cells_of(r, set(rm.cells)) for r, rm in models.items()}
        self._clear()
        self.searches = 0
        self.walks = 0

    def _clear(self) -> None:
        self.holds: dict[int, int] = {}  # robot -> the cell it holds
        self.occ: dict[int, list[int]] = {}  # cell -> robots holding it
        self.key: dict[int, float] = {}
        self.order: list[int] = []
        self.keys: list[float] = []
        self.path: dict[int, list[int]] = {}  # witness, path[r][0] is r's state
        self.pcount: dict[int, dict[int, int]] = {}  # cells the witness enters
        self.uses: dict[int, set[int]] = {}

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
        self.valid = order is not None and all(self._free_path(r) for r in pending if r not in self.holds)
        if not self.valid:
            return False
        assert order is not None
        for k, (r, path) in enumerate(order):
            self._place(r, float(k + 1))
            self._set_path(r, path)
        return True

    def _free_path(self, r: int) -> bool:
        """A robot that holds no cell finishes last: a path around the obstacles."""
        path = self._search(r, self.state[r], self._obstacle)[0]
        if path is None:
            return False
        self.path[r] = path
        return True

    def _greedy(self, robots: Sequence[int]) -> list[tuple[int, list[int]]] | None:
        """Eliminate ``robots`` one at a time, each avoiding those not yet eliminated."""
        remaining = set(robots)
        waiting: dict[int, set[int]] = {}  # robot -> cells in its way
        out: list[tuple[int, list[int]]] = []
        todo = list(robots)
        while todo:
            r = todo.pop(0)
            path, blockers = self._search(r, self.state[r], self._held_by(r, remaining))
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

    def _held_by(self, rid: int, remaining: set[int]) -> Blocked:
        occ, clash, obstacles = self.occ, self.mutex.clash, self.obstacles

        def blocked(c: int) -> bool:
            if c in obstacles:
                return True
            for h in occ.get(c, ()):
                if h != rid and h in remaining and clash(rid, h, c):
                    return True
            return False

        return blocked

    def _obstacle(self, c: int) -> bool:
        return c in self.obstacles

    # -- moves -----------------------------------------------------------------

    def check(self, rid: int, state: int) -> _Plan | None:
        """Does the state after robot ``rid`` moves to ``state`` pass?  A plan
        to :meth:`apply`, or None (the robots in the way: :attr:`last_waits`)."""
        self.last_waits: frozenset[int] = frozenset()
        if not self.valid:
            return None
        b = self._cell_held(rid, state)
        if b is None:
            return self._leave(rid, state)
        if any(h != rid and self.mutex.clash(rid, h, b) for h in self.occ.get(b, ())):
            self.last_waits = frozenset(self.occ[b])
            return None  # two robots in one cell
        plan = _Plan(rid, state, b)
        ky = self.key.get(rid, self._after_last())
        view = _View(self, rid, self.holds.get(rid), b, state)
        own = self._own_path(rid, state, view.later_than(rid, ky))
        failing = []
        for x in sorted(self.uses.get(b, ()), key=self.key.__getitem__):
            if x == rid or self.key[x] >= ky or not self.mutex.clash(x, rid, b):
                continue
            path = self._search(x, self.state[x], view.later_than(x, self.key[x]), self.path[x])[0]
            if path is None:
                failing.append(x)
            else:
                plan.paths[x] = path
        if own is not None and not failing:
            plan.paths[rid] = own
            if rid not in self.key:
                plan.keys[rid] = ky
            return plan
        return self._harder(plan, view, own, failing, ky)

    def _harder(self, plan: _Plan, view: "_View", own, failing: list[int], ky: float) -> _Plan | None:
        rid = plan.robot
        if failing:
            first = failing[0]
            kf = self.key[first]
            before = self._search(rid, plan.state, view.from_key(rid, kf))[0]
            if before is not None:  # y finishes just before the first robot that needs b
                plan.paths = {x: p for x, p in plan.paths.items() if self.key[x] < kf}
                plan.paths[rid] = before
                plan.keys[rid] = self._key_before(first)
                return plan
            if self._mutual(first, rid, view):
                self.last_waits = frozenset({first})
                return None
        return self._walk(plan, view, ky, failing)

    def _mutual(self, x: int, y: int, view: "_View") -> bool:
        """x cannot pass y's new cell and y cannot pass x's cell: a certain deadlock."""
        b, cx = view.b, self.holds[x]
        if not self.mutex.clash(x, y, cx):
            return False
        alone_x = self._search(x, self.state[x], lambda c: c == b or c in self.obstacles)[0]
        if alone_x is not None:
            return False
        return self._search(y, view.state_of(y), lambda c: c == cx or c in self.obstacles)[0] is None

    def _walk(self, plan: _Plan, view: "_View", ky: float, failing: list[int]) -> _Plan | None:
        """Greedy elimination in the order, from the first robot the move concerns."""
        self.walks += 1
        rid = plan.robot
        starts = [self.key[x] for x in failing] + [ky]
        start = bisect_left(self.keys, min(starts))
        plan.paths = {x: p for x, p in plan.paths.items() if self.key[x] < min(starts)}
        segment = self.order[start:]
        if rid not in self.key:
            segment = segment + [rid]
        remaining = set(segment)
        deferred: dict[int, set[int]] = {}
        done: list[tuple[int, list[int]]] = []
        passed = False
        for z in segment:
            passed = passed or z == rid
            path, blockers = self._finish(z, view, remaining, deferred, plan)
            if path is None:
                deferred[z] = blockers
            else:
                self._eliminate(z, path, view, remaining, deferred, done, plan)
            if passed and not deferred:
                break
        if deferred:
            self.last_waits = frozenset(self._owners(view, set().union(*deferred.values())) - {rid})
            return None
        low = self.keys[start - 1] if start else 0.0
        high_i = start + len(done) - (0 if rid in self.key else 1)
        high = self.keys[high_i] if high_i < len(self.keys) else low + len(done) + 1.0
        step = (high - low) / (len(done) + 1)
        for k, (z, path) in enumerate(done):
            plan.keys[z] = low + step * (k + 1)
            if path is not self.path.get(z):
                plan.paths[z] = path
        return plan

    def _finish(self, z, view, remaining, deferred, plan):
        """z's way to delivery past the robots still remaining: its witness if
        that still holds, else a new search (path, blocking cells)."""
        if z == plan.robot:
            state = plan.state
            path = self.path.get(z)
            suffix = path[1:] if path and len(path) > 1 and path[1] == state else None
        else:
            state, suffix = self.state[z], self.path[z]
        if suffix is not None and not self._crosses(z, suffix, view, remaining, deferred):
            return suffix, set()
        return self._search(z, state, view.among(z, remaining), suffix)

    def _crosses(self, z, path, view, remaining, deferred) -> bool:
        """Does z's old witness meet a robot that is now after it: y at b, or a deferred one?"""
        if z == view.robot:  # its witness was checked against no one when it held no cell
            cells = self.models[z].cells
            counts: Mapping[int, int] | set[int] = {cells[s] for s in path[1:]}
        else:
            counts = self.pcount.get(z, {})
        if view.robot != z and view.robot in remaining and view.b in counts and self.mutex.clash(z, view.robot, view.b):
            return True
        for d in deferred:
            c = view.holds(d)
            if c is not None and c in counts and self.mutex.clash(z, d, c):
                return True
        return False

    def _eliminate(self, z, path, view, remaining, deferred, done, plan) -> None:
        """z finishes; robots that were waiting for its cell try again, in turn."""
        stack = [(z, path)]
        while stack:
            r, p = stack.pop()
            done.append((r, p))
            remaining.discard(r)
            freed = view.holds(r)
            for w in sorted(w for w, cells in deferred.items() if freed in cells):
                got, blockers = self._search(w, view.state_of(w), view.among(w, remaining))
                if got is None:
                    deferred[w] = blockers
                else:
                    del deferred[w]
                    stack.append((w, got))

    def _owners(self, view: "_View", cells: Iterable[int]) -> set[int]:
        return {h for c in cells for h in view.holders(c)}

    def _leave(self, rid: int, state: int) -> _Plan | None:
        """A move onto no held cell (the delivery): it only frees a cell."""
        plan = _Plan(rid, state, None)
        path = self.path.get(rid)
        if path and len(path) > 1 and path[1] == state:
            plan.paths[rid] = path[1:]
            return plan
        got = self._search(rid, state, self._obstacle)[0]
        if got is None:
            return None
        plan.paths[rid] = got
        return plan

    def _own_path(self, rid: int, state: int, blocked: Blocked) -> list[int] | None:
        path = self.path.get(rid)
        if path and len(path) > 1 and path[1] == state:
            return path[1:]
        return self._search(rid, state, blocked, path)[0]

    def apply(self, plan: _Plan) -> None:
        """Make the plan's move the committed state."""
        rid = plan.robot
        old = self.holds.pop(rid, None)
        if old is not None:
            self.occ[old].remove(rid)
            if not self.occ[old]:
                del self.occ[old]
        self.state[rid] = plan.state
        if plan.holds is None:
            self._unplace(rid)
            self._set_path(rid, plan.paths[rid], index=False)
            if plan.state in self.models[rid].automaton.marked:
                self._drop_path(rid)
            return
        self.holds[rid] = plan.holds
        self.occ.setdefault(plan.holds, []).append(rid)
        for r, k in plan.keys.items():
            self._unplace(r)
            self._place(r, k)
        for r, p in plan.paths.items():
            self._set_path(r, p)
        if len(self.order) > 1 and min(b - a for a, b in zip(self.keys, self.keys[1:])) < 1e-9:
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
        self.keys = [float(k + 1) for k in range(len(self.order))]
        self.key = dict(zip(self.order, self.keys))

    def _set_path(self, rid: int, path: list[int], index: bool = True) -> None:
        self._drop_path(rid)
        self.path[rid] = path
        if not index:
            return
        rm = self.models[rid]
        guarded = self._guarded[rid]
        counts: dict[int, int] = {}
        for s in path[1:]:
            c = rm.cells[s]
            if c in guarded:
                counts[c] = counts.get(c, 0) + 1
        self.pcount[rid] = counts
        for c in counts:
            self.uses.setdefault(c, set()).add(rid)

    def _drop_path(self, rid: int) -> None:
        self.path.pop(rid, None)
        for c in self.pcount.pop(rid, {}):
            users = self.uses.get(c)
            if users is not None:
                users.discard(rid)
                if not users:
                    del self.uses[c]

    def _search(self, rid: int, start: int, blocked: Blocked,
                prefer: Sequence[int] | None = None) -> tuple[list[int] | None, set[int]]:
        """A path of ``rid``'s model from ``start`` to delivery avoiding
        ``blocked`` cells (depth first, along ``prefer`` where it can), and the
        blocked cells it met."""
        self.searches += 1
        rm = self.models[rid]
        g = rm.automaton
        delta, marked, cells = g.delta, g.marked, rm.cells
        if start in marked:
            return [start], set()
        ahead = {s: t for s, t in zip(prefer, prefer[1:])} if prefer else {}
        met: set[int] = set()
        dead: set[int] = set()
        path = [start]
        options = [self._successors(delta[start], ahead.get(start))]
        while options:
            if not options[-1]:
                options.pop()
                dead.add(path.pop())
                continue
            t = options[-1].pop()
            if t in dead:
                continue
            c = cells[t]
            if blocked(c):
                met.add(c)
                dead.add(t)
                continue
            path.append(t)
            if t in marked:
                return path, met
            options.append(self._successors(delta[t], ahead.get(t)))
        return None, met

    @staticmethod
    def _successors(d: Mapping[int, int], preferred: int | None) -> list[int]:
        """Successors to try, the preferred one last (popped first)."""
        out = [d[lab] for lab in sorted(d, reverse=True)]
        if preferred is not None and preferred in out:
            out.remove(preferred)
            out.append(preferred)
        return out

    # -- answers -----------------------------------------------------------------

    def completion(self) -> Completion:
        """The order as a :class:`~.blocking.Completion` (robots in the
        order, then those holding no cell, and the first move)."""
        if not self.valid:
            return Completion(None, None)
        rest = sorted(r for r, s in self.state.items()
                      if r not in self.key and s not in self.models[r].automaton.marked)
        order = tuple(self.order) + tuple(rest)
        first = None
        for r in order:
            path = self.path.get(r)
            if path and len(path) > 1:
                first = (r, _label(self.models[r].automaton.delta[path[0]], path[1]))
                break
        return Completion(order, first)

    def next_move(self, rid: int) -> int | None:
        """The first event of ``rid``'s witness (None at delivery)."""
        path = self.path.get(rid)
        if not path or len(path) < 2:
            return None
        return _label(self.models[rid].automaton.delta[path[0]], path[1])


def _label(d: Mapping[int, int], target: int) -> int:
    for lab, t in d.items():
        if t == target:
            return lab
    raise ValueError(f"no event leads to state {target}")


class _View:
    """The holdings with one robot's move applied, for a tentative check."""

    def __init__(self, order: CompletionOrder, robot: int, a: int | None, b: int, state: int) -> None:
        self.o = order
        self.robot = robot
        self.a = a
        self.b = b
        self.state = state

    def holders(self, c: int) -> list[int]:
        hs = self.o.occ.get(c, [])
        if c == self.a:
            hs = [h for h in hs if h != self.robot]
        if c == self.b:
            hs = hs + [self.robot]
        return hs

    def holds(self, rid: int) -> int | None:
        return self.b if rid == self.robot else self.o.holds.get(rid)

    def state_of(self, rid: int) -> int:
        return self.state if rid == self.robot else self.o.state[rid]

    def _blocked(self, rid: int, keep: Callable[[int], bool]) -> Blocked:
        clash, obstacles = self.o.mutex.clash, self.o.obstacles

        def blocked(c: int) -> bool:
            if c in obstacles:
                return True
            for h in self.holders(c):
                if h != rid and keep(h) and clash(rid, h, c):
                    return True
            return False

        return blocked

    def later_than(self, rid: int, k: float) -> Blocked:
        """Cells held by robots after key ``k`` (the moving robot at its key)."""
        key = self.o.key
        mover_key = key.get(self.robot, float("inf"))
        return self._blocked(rid, lambda h: (mover_key if h == self.robot else key[h]) > k)

    def from_key(self, rid: int, k: float) -> Blocked:
        """Cells held by every robot from key ``k`` on (the mover excepted)."""
        key = self.o.key
        return self._blocked(rid, lambda h: h != self.robot and key[h] >= k)

    def among(self, rid: int, remaining: set[int]) -> Blocked:
        return self._blocked(rid, remaining.__contains__)
