"""The ``local`` reading's moves in flight, as the host permits them.

The rule is the one of :mod:`lookahead_dsl.online.parallel` (its
:class:`~lookahead_dsl.online.parallel.Dispatcher`): a move may start when
the local supervisors of its robot enable it, its cells are held by no
other robot, the pair rule holds with every move under way that shares a
local supervisor with it, and the banker's test passes after it; with the
``rescue`` guard a robot its local supervisors stop takes its witness's next
step.  Two differences for real robots: every move takes time, the move in
from the waiting area and the move out to the delivery too (they are under
way from the permit to its ``done``, holding the grid cell they leave or
enter), and a robot is asked only while it is connected (one asleep is asked
again when it says hello).

The work of a report follows the robots it concerns, not the fleet: after a
``done`` the dispatcher names the robots to ask again (those holding a cell
of the moving robot's windows, those waiting for it); only these are asked,
most moves left first.  When nothing is under way and none of them can
move, every robot is asked once more, then the first robot of the
completion order takes a step (the global rescue); only if that fails too is
the run blocked.  A ``busy`` fault, a change of the spec, a removal or a
permit it did not choose (a log replayed on ``--resume``) rebuild the
dispatcher at the fleet's state (:meth:`LocalMoves.reset`), once, before
the next decision.
"""

from __future__ import annotations

import heapq
import time
from typing import TYPE_CHECKING, Container

from ..online.parallel import Dispatcher, Move

if TYPE_CHECKING:
    from .fleet import Fleet, Permit


class _TimedDispatcher(Dispatcher):
    """Every move is under way until its ``done`` (see the module docstring).
    Permits carry no notes, so with ``guard plan`` the local supervisors are
    not asked (a planned step starts whatever they say)."""

    notes = False

    def instant(self, move: Move) -> bool:
        return False


class LocalMoves:
    """The moves rule of the ``local`` reading (see the module docstring)."""

    def __init__(self, fleet: Fleet) -> None:
        self.fleet = fleet
        self.supervisor_seconds = 0.0
        self.why_blocked: str | None = None
        self.reset()

    def reset(self) -> None:
        """A dispatcher afresh at the fleet's state, with its permits under way."""
        f = self.fleet
        t0 = time.perf_counter()
        d = self.d = _TimedDispatcher(f.sup, f.global_state(), moving=self._targets())
        d.floor.key = lambda r: (-f.moves_left(r), r)  # robots waiting to enter, asked again best first
        order, d.order = d.order, None  # moves already permitted go under way as they are
        plan, d.plan = d.plan, None
        limit, d.floor.limit = d.floor.limit, None
        for p in f.moving.values():
            d.start(self._move(p))
        d.order, d.plan, d.floor.limit = order, plan, limit  # the plan starts where these moves end
        if order is not None and f.moving:
            order.reset(self._projected())
        self.supervisor_seconds += time.perf_counter() - t0
        self.woken: set[int] = set(f.state)
        self.asleep: set[int] = set()
        self.why_blocked = None
        self.stale = False

    def _move(self, p: Permit) -> Move:
        rm = self.fleet.sup.robot_model(p.robot)
        s = self.fleet.state[p.robot]
        return Move(p.robot, p.event, s, rm.automaton.delta[s][p.event], p.src, p.dst, 0)

    def _targets(self) -> dict[int, int]:
        """The robots under way and the states they are moving to."""
        return {p.robot: self._move(p).target for p in self.fleet.moving.values()}

    def _projected(self) -> dict[int, int]:
        after = dict(self.fleet.state)
        for p in self.fleet.moving.values():
            after[p.robot] = self._move(p).target
        return after

    # -- decisions ------------------------------------------------------------------

    def propose(self, ready: Container[int]) -> list[Permit]:
        f = self.fleet
        if self.stale:
            self.reset()
        t0 = time.perf_counter()
        chosen = self._ask(self.woken, ready)
        self.woken = set()
        if not chosen and not f.moving and not self.asleep:
            everyone = {r for r in f.state if self.d.idle(r)}
            chosen = self._ask(everyone, ready) or self._rescue(ready)
            self.woken = set()
            if not chosen and not self.asleep and not f.delivered():
                self.why_blocked = self.d.why_stuck or (
                    "no robot may take its next planned step"
                    if self.d.plan is not None
                    else "no robot may move and the completion order finds no step"
                )
        self.supervisor_seconds += time.perf_counter() - t0
        return [f.permit(m.robot, m.label, m.src, m.dst) for m in chosen]

    def _ask(self, robots: set[int], ready: Container[int]) -> list[Move]:
        """Ask ``robots`` (and whom their starts wake), most moves left first."""
        f, d = self.fleet, self.d
        heap = [(-f.moves_left(r), r) for r in robots]
        heapq.heapify(heap)
        queued = set(robots)
        chosen: list[Move] = []
        while heap:
            if f.max_moving is not None and len(f.moving) + len(chosen) >= f.max_moving:
                self.woken |= queued  # asked again once a move ends
                break
            _, r = heapq.heappop(heap)
            queued.discard(r)
            if not d.idle(r) or r in f.moving:
                continue
            if r not in ready:
                self.asleep.add(r)
                continue
            d.woken = set()
            move = self._first(r)
            if move is not None:
                chosen.append(move)
            for y in d.woken - queued:
                heapq.heappush(heap, (-f.moves_left(y), y))
                queued.add(y)
        return chosen

    def _first(self, r: int) -> Move | None:
        """Robot ``r``'s first move that may start (started), or None."""
        d, f = self.d, self.fleet
        rm, s = d.models[r], d.state[r]
        for label in d.candidates(r):
            t = rm.automaton.delta[s].get(label)
            if t is None or not f.free(r, rm.cells[t]):
                continue  # its target is held: no pair check for a move that cannot start
            m = d.may_start(r, label, 0)
            if m is not None and d.start(m):
                return m
        return d.local_rescue(r, 0)

    def _rescue(self, ready: Container[int]) -> list[Move]:
        """Nothing moves and nobody may: the completion order's first robot steps on."""
        d = self.d
        if d.order is None or self.fleet.sup.settings.guard != "rescue":
            return []
        c = d.order.completion()
        if not c.possible or c.first_move is None:
            return []
        rid, label = c.first_move
        if rid not in ready:
            return []
        rm = d.models[rid]
        s = d.state[rid]
        t = rm.automaton.delta[s][label]
        move = Move(rid, label, s, t, rm.cells[s], rm.cells[t], 0, note=f"rescue: robot {rid} moves on toward delivery")
        return [move] if self.fleet.free(rid, move.dst) and d.start(move) else []

    def blocked(self) -> str | None:
        return None if self.stale else self.why_blocked

    # -- what the fleet tells ---------------------------------------------------------

    def wake(self, rid: int) -> None:
        self.asleep.discard(rid)
        self.woken.add(rid)
        self.why_blocked = None

    def issued(self, p: Permit) -> None:
        m = self.d.under_way.get(p.robot)
        if m is None or m.label != p.event:
            self.stale = True  # a permit this rule did not choose (a log replayed): rebuilt when asked

    def fired(self, p: Permit) -> None:
        if self.stale or p.robot not in self.d.under_way:
            self.stale = True
            return
        t0 = time.perf_counter()
        self.woken |= self.d.done(p.robot)
        self.woken.add(p.robot)
        self.supervisor_seconds += time.perf_counter() - t0

    def refused(self, p: Permit) -> None:
        self.stale = True  # the move was not taken: the dispatcher forgets it when rebuilt
