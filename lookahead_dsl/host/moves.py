"""Which moves the host permits now: one rule per kind of reading.

:class:`WholeFleetMoves` serves the readings that decide over the whole
fleet at once (``window``, ``horizon``).  A move of robot k is permitted at
the state q of the events fired so far, in the spec's choice order, when

1. the event is in gamma(q) of the online supervisor with its blocking guard;
2. its robot is connected and has no permit outstanding;
3. its target cell is held by no other robot (every robot holds its cell; a
   robot with a permit outstanding holds its target too) and is no obstacle;
4. with every move under way, the pair passes the supervisor's
   :meth:`~lookahead_dsl.online.OnlineSupervisor.pair_safe` (both in gamma(q),
   each still in SUP(q) after the other, in both orders);
5. the state after all moves under way and this one still passes the
   banker's test (an order in which the robots finish one at a time).

Such a decision looks at every robot, so its work grows with the fleet
however little the host adds.  docs/host.md explains why the rules keep the
fleet safe and unstranded.

A rule is told of every permit issued, fired or refused (:meth:`issued`,
:meth:`fired`, :meth:`refused`), of a robot that can take permits again
(:meth:`wake`) and of states changed behind its back (:meth:`reset`: a
change of the spec, a removal); :meth:`blocked` says why nothing can move
when nothing is under way.  :attr:`supervisor_seconds` adds up the time
spent in the supervisor, so that the host's own share can be told apart.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Container, Protocol

from ..online.supervisor import Decision

if TYPE_CHECKING:
    from .fleet import Fleet, Permit


class MovesRule(Protocol):
    supervisor_seconds: float

    def propose(self, ready: Container[int]) -> list[Permit]: ...
    def blocked(self) -> str | None: ...
    def wake(self, rid: int) -> None: ...
    def issued(self, p: Permit) -> None: ...
    def fired(self, p: Permit) -> None: ...
    def refused(self, p: Permit) -> None: ...
    def reset(self) -> None: ...


def moves_rule(fleet: Fleet) -> MovesRule:
    """The rule for the reading of ``fleet``'s supervisor."""
    if fleet.sup.settings.reading == "local":
        from .local_moves import LocalMoves

        return LocalMoves(fleet)
    return WholeFleetMoves(fleet)


class WholeFleetMoves:
    """Rules 1-5 at q (see the module docstring)."""

    def __init__(self, fleet: Fleet) -> None:
        self.fleet = fleet
        self.supervisor_seconds = 0.0
        self._decision: tuple[int, Decision] | None = None

    def decision(self) -> Decision:
        """gamma(q) at the fleet's state, decided once per state."""
        f = self.fleet
        if self._decision is None or self._decision[0] != f.version:
            t0 = time.perf_counter()
            d = f.sup.decide(f.global_state())
            self.supervisor_seconds += time.perf_counter() - t0
            self._decision = (f.version, d)
        return self._decision[1]

    def propose(self, ready: Container[int]) -> list[Permit]:
        f = self.fleet
        decision = self.decision()
        moving = [p.event for p in f.moving.values()]
        after: dict[int, int] | None = None
        projected_ok = False
        chosen: list[Permit] = []
        taken: dict[int, int] = {}  # cell -> robot of the permits chosen here
        chosen_robots: set[int] = set()
        for ev in self._ordered(decision.enabled):
            if f.max_moving is not None and len(moving) >= f.max_moving:
                break
            move = self._candidate(ev, ready, taken, chosen_robots)
            if move is None:
                continue
            rid, t, src, dst = move
            if after is None:
                after = self._projected()
                projected_ok = self._completes(after)
            if projected_ok:
                trial = {**after, rid: t}
                if not self._pairs_safe(decision, moving, ev) or not self._completes(trial):
                    continue
                after = trial
            elif moving:
                continue  # no projected completion: one move at a time, as the supervisor says
            chosen.append(f.permit(rid, ev, src, dst))
            moving.append(ev)
            taken[dst] = rid
            chosen_robots.add(rid)
            if not projected_ok:
                break
        return chosen

    def _pairs_safe(self, decision: Decision, moving: list[int], ev: int) -> bool:
        t0 = time.perf_counter()
        ok = all(self.fleet.sup.pair_safe(decision, a, ev) for a in moving)
        self.supervisor_seconds += time.perf_counter() - t0
        return ok

    def _completes(self, states: dict[int, int]) -> bool:
        sup = self.fleet.sup
        t0 = time.perf_counter()
        ok = sup.completion(tuple(states[r] for r in sup.robot_ids)).possible
        self.supervisor_seconds += time.perf_counter() - t0
        return ok

    def _projected(self) -> dict[int, int]:
        """Every robot's state once the moves under way have fired (they commute)."""
        f = self.fleet
        after = dict(f.state)
        for p in f.moving.values():
            after[p.robot] = f.sup.robot_model(p.robot).automaton.delta[after[p.robot]][p.event]
        return after

    def _candidate(
        self, ev: int, ready: Container[int], taken: dict[int, int], chosen_robots: set[int]
    ) -> tuple[int, int, int, int] | None:
        """(robot, next state, from, to) when rules 2 and 3 let event ``ev`` go."""
        f = self.fleet
        rid = f.robot_of(ev)
        if rid is None or rid not in ready or rid in f.moving or rid in chosen_robots:
            return None
        rm = f.sup.robot_model(rid)
        s = f.state[rid]
        t = rm.automaton.delta[s].get(ev)
        if t is None:
            return None
        src, dst = rm.cells[s], rm.cells[t]
        return (rid, t, src, dst) if f.free(rid, dst, taken) else None

    def _ordered(self, enabled: tuple[int, ...]) -> list[int]:
        f = self.fleet

        def left(lab: int) -> int:
            rid = f.robot_of(lab)
            return 0 if rid is None else f.moves_left(rid)

        return f.policy.order(list(enabled), left)

    def blocked(self) -> str | None:
        d = self.decision()
        return None if d.enabled else d.reason or "no move is possible"

    def wake(self, rid: int) -> None:
        pass  # every robot is asked at every decision

    def issued(self, p: Permit) -> None:
        pass

    def fired(self, p: Permit) -> None:
        pass  # the fleet's version moved on: the next decision is made afresh

    def refused(self, p: Permit) -> None:
        pass

    def reset(self) -> None:
        self._decision = None
