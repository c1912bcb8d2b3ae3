"""Robots moving at once: the ``local`` reading's decisions with moves under way.

A move takes one tick; the move in from the waiting area and the move out to
the delivery take none (the makespan counts grid moves only).  At each tick
the moves under way end (``done``: each fires in the supervisor's state q,
the events fired so far), then robots start new moves, most preferred first,
while the rules allow.  A move e of robot x may start at q when

1. e is enabled at q by the local supervisors (gamma(q) of the ``local``
   reading);
2. its target cell is not held: a moving robot holds both its cells, so
   whatever order the moves end in, no two robots are ever in one cell;
3. with every move m under way (robot y) the pair rule holds: the four cells
   are distinct, and m is still enabled after e and e after m (both orders)
   by the local supervisors that hold both robots; robots that share no
   local supervisor at q, after e or after m, commute;
4. the guard: the state after every move under way and e still has a
   completion order (:class:`~.order.CompletionOrder`, the banker's test);
5. with ``admit K``, a move in from the waiting area only while fewer than K
   robots are on the grid (:mod:`.admit`).

With the ``rescue`` guard, when nothing is under way and no robot may start,
the first robot of the completion order takes the next step of its witness
(a move outside the local supervisors, noted in the trace).

With ``guard plan`` (:mod:`.plan`) rules 3 to 5 give way to the plan's cell
order: a robot's only candidate is its planned step, which may start when
its cells are not held and the order allows it (the robot is its target's
next visitor, and the cell is empty).  The order alone keeps the safety
property and delivers everyone; the local supervisors are kept up to date
and asked first, and a planned step they disable starts all the same (noted
``plan:`` in the trace).  There is no pair rule and no admission limit: the
plan was made with moves in flight and says when each robot enters.

Robots are asked most moves left first.  With ``choice late`` they are asked
in the order of their lateness (most moves left, then longest wait), and a
waiting robot holds off the moves of robots less late than it that would
meet it head on along its way (:mod:`.late`); when nothing is under way and
no robot may start, everyone is asked again with no robot held off.

The work is incremental: after a ``done`` only the robots that hold a cell of
the moving robot's old or new window are asked again, and a robot the guard
refused is asked again when a robot in its way starts a move.

:func:`run_parallel` runs a prepared supervisor this way and writes the typed
trace of :mod:`.trace`: each event records its robot, cells, tick, the
supervisor's time for it (every check of the move until it started, and its
``done``) and the sizes of the local supervisors that held the robot, one
number each (never their product); snapshots of every robot's cell come
every ``snapshot_every`` events.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass
from typing import Callable, Mapping

from .admit import Floor
from .late import LateRule
from .order import CompletionOrder
from .plan import PlanError, PlanOrder
from .policy import moves_to_marker
from .supervisor import OnlineSupervisor
from .trace import SNAPSHOT_EVERY, Header, Scalar, Trace, TraceBuilder

WALK_LIMIT = 8


@dataclass(frozen=True)
class Move:
    """One event: a robot's move from one state to the next."""

    robot: int
    label: int
    source: int  # model states
    target: int
    src: int  # cells
    dst: int
    tick: int  # the tick it starts
    note: str | None = None


@dataclass(frozen=True)
class FiredEvent:
    """An event of a parallel run, in the order the moves started."""

    move: Move
    seconds: float
    sizes: tuple[int, ...]  # |SUP_c| of the local supervisors that held the robot


class Dispatcher:
    """Which moves may start now, with moves under way (see the module docstring)."""

    notes = True  # whether moves carry notes (with ``guard plan``: a planned step the local supervisors disable)

    def __init__(
        self,
        sup: OnlineSupervisor,
        start: tuple[int, ...] | None = None,
        clock: Callable[[], float] = time.perf_counter,
        moving: Mapping[int, int] | None = None,
    ) -> None:
        """``moving``: robots with a move under way and the state it goes to
        (with ``guard plan`` they are planned from there; the caller starts
        those moves)."""
        self.sup = sup
        self.clock = clock  # what a decision's seconds are measured with
        self.ids = sup.robot_ids
        self.models = {r: sup.robot_model(r) for r in self.ids}
        self.table = sup.local_table()
        self.state = dict(zip(self.ids, start if start is not None else sup.initial_state()))
        self.table.reset(tuple(self.state[r] for r in self.ids))
        self.exempt = sup.mutex.exempt
        admit = sup.settings.admit if sup.settings.guard != "plan" else None  # the plan says who enters when
        self.floor = Floor(admit, self.exempt, {r: self.models[r].cells[s] for r, s in self.state.items()})
        guard = sup.settings.guard
        self.order: CompletionOrder | None = None
        self.plan: PlanOrder | None = None
        self.why_stuck: str | None = None  # when ``guard plan`` finds no plan
        if guard == "plan":
            try:
                self.plan = PlanOrder(self.models, self.exempt, self.state, moving, sup.obstacles)
            except PlanError as e:
                self.why_stuck = f"no timed plan: {e}"
        elif guard != "off":
            self.order = CompletionOrder(self.models, sup.mutex, sup.obstacles, WALK_LIMIT)
            self.order.reset(self.state)
        self.under_way: dict[int, Move] = {}
        self.held: dict[int, int] = {}  # cell -> robot moving through it
        self.ahead: dict[int, set[int]] = {}  # cell -> moving robots whose window after the move has it
        self.guard_waits: dict[int, set[int]] = {}  # robot -> robots refused because of it
        self.pair_waits: dict[int, set[int]] = {}
        self.woken: set[int] = set()  # robots to ask again after the last start
        self.late: LateRule | None = None  # the ``late`` choice's rule, when chosen
        self.hold = True  # whether late robots hold others off now

    # -- questions ---------------------------------------------------------------

    def idle(self, rid: int) -> bool:
        return rid not in self.under_way and not self.delivered(rid)

    def delivered(self, rid: int) -> bool:
        return self.state[rid] in self.models[rid].automaton.marked

    def all_delivered(self) -> bool:
        return all(self.delivered(r) for r in self.ids)

    def instant(self, move: Move) -> bool:
        """Moves in from the waiting area and out to the delivery take no tick."""
        return move.src in self.exempt or move.dst in self.exempt

    def candidates(self, rid: int) -> list[int]:
        """Robot ``rid``'s enabled events, its witness's next move first (with
        ``guard plan``: its next planned step, whatever the local supervisors say)."""
        if self.plan is not None or self.why_stuck is not None:
            step = self.plan.next_move(rid) if self.plan is not None else None
            return [] if step is None else [step]
        labels = sorted(self.table.allowed[rid])
        first = self.order.next_move(rid) if self.order is not None else None
        if first in labels:
            labels.remove(first)
            labels.insert(0, first)
        return labels

    def may_start(self, rid: int, label: int, tick: int) -> Move | None:
        """The move if rules 1-3 allow it now (rule 4 is :meth:`start`'s)."""
        rm = self.models[rid]
        s = self.state[rid]
        t = rm.automaton.delta[s].get(label)
        if t is None:
            return None
        src, dst = rm.cells[s], rm.cells[t]
        # with the plan guard the local supervisors' answer is only noted (not read when nothing records notes)
        allowed = (self.plan is not None and not self.notes) or label in self.table.allowed[rid]
        if not self._admitted(rid, src, dst) or not (allowed or self.plan is not None):
            return None
        if (dst not in self.exempt and dst in self.held) or (src not in self.exempt and src in self.held):
            return None
        note = None
        if self.plan is not None:
            if not self.plan.may_start(rid, label):
                return None  # asked again when its target's last robot leaves (:meth:`_fire`)
            if not allowed:
                note = f"plan: robot {rid} takes its planned step, which its local supervisors disable"
        move = Move(rid, label, s, t, src, dst, tick, note=note)
        if self.plan is None and self.late_holds(rid, t, src, dst, tick):
            return None
        for y in self._interacting(rid, t) if self.plan is None else ():
            if not self.pair_safe(move, self.under_way[y]):
                self.pair_waits.setdefault(y, set()).add(rid)
                return None
        return move

    def _admitted(self, rid: int, src: int, dst: int) -> bool:
        """``admit K`` (:mod:`.admit`): whether ``rid`` may start ``src -> dst``.
        A robot refused a move in leaves the local supervisors while it
        waits (:meth:`~.local.LocalTable.hide`: it cannot enter, so it holds
        no one back); asked again with room on the grid, it is back in them
        before its move is checked."""
        if not self.floor.admits(rid, src, dst):
            self.woken |= self.table.hide(rid)
            return False
        if rid in self.table.hidden:
            self.woken |= self.table.show(rid)
        return True

    def late_holds(self, rid: int, target: int, src: int, dst: int, tick: int) -> bool:
        """With ``choice late``, a later robot waiting holds this move off (:mod:`.late`)."""
        return (
            self.late is not None
            and self.hold
            and self.late.holds_off(rid, target, src, dst, tick, self.waits_for) is not None
        )

    def waits_for(self, rid: int, other: int) -> bool:
        """Robot ``rid`` was refused because of robot ``other`` (the guard or the pair rule)."""
        return rid in self.guard_waits.get(other, ()) or rid in self.pair_waits.get(other, ())

    def _interacting(self, rid: int, target: int) -> set[int]:
        """Moving robots that may share a local supervisor with ``rid`` at q,
        after its move, or after theirs."""
        after = self.sup._windows[rid].get(target, self.table.n)
        cells = self.table.cells_of[rid] | (after.guarded or frozenset())
        out: set[int] = set()
        for c in cells:
            for y in self.table.holders.get(c, ()):
                if y in self.under_way:
                    out.add(y)
            out |= self.ahead.get(c, set())
        out.discard(rid)
        return out

    def pair_safe(self, a: Move, b: Move) -> bool:
        """The pair rule of the ``local`` reading for two moves at the state q
        (see the module docstring, rules 2 and 3)."""
        if a.robot == b.robot:
            return False
        cells_a = {c for c in (a.src, a.dst) if c not in self.exempt}
        cells_b = {c for c in (b.src, b.dst) if c not in self.exempt}
        if cells_a & cells_b:
            return False
        table = self.table
        if a.label not in table.allowed[a.robot] or b.label not in table.allowed[b.robot]:
            return False
        return a.label in table.allowed_after(a.robot, {b.robot: b.target}) and b.label in table.allowed_after(
            b.robot, {a.robot: a.target}
        )

    def local_rescue(self, rid: int, tick: int) -> Move | None:
        """With the ``rescue`` guard, a robot whose local supervisors enable none
        of its moves takes the next step of its witness, when that step's cells
        are not held and the banker's test passes after it (rule 4); started,
        or None."""
        if self.order is None or self.sup.settings.guard != "rescue" or self.table.allowed[rid]:
            return None
        label = self.order.next_move(rid)
        if label is None:
            return None
        rm = self.models[rid]
        s = self.state[rid]
        t = rm.automaton.delta[s][label]
        src, dst = rm.cells[s], rm.cells[t]
        if (dst not in self.exempt and dst in self.held) or (src not in self.exempt and src in self.held):
            return None
        if self.late_holds(rid, t, src, dst, tick):
            return None
        move = Move(rid, label, s, t, src, dst, tick, note=f"rescue: robot {rid} moves on toward delivery")
        return move if self.start(move) else None

    # -- changes -----------------------------------------------------------------

    def start(self, move: Move) -> bool:
        """``admit K`` (:mod:`.admit`), rule 4 and, when they hold, the move is
        under way (or done, when instant)."""
        if not self._admitted(move.robot, move.src, move.dst):
            return False
        if self.order is not None and not self._commit(move):
            return False
        if self.plan is not None:
            self.plan.started(move.robot)
        self.floor.started(move.robot, move.dst)
        for y in self.guard_waits.pop(move.robot, set()):
            self.woken.add(y)
        if self.late is not None:
            self.woken |= self.late.moves(move.robot)
        if self.instant(move):
            self.woken |= self._fire(move)
            return True
        self.under_way[move.robot] = move
        for c in (move.src, move.dst):
            if c not in self.exempt:
                self.held[c] = move.robot
        if self.plan is None:  # the pair rule's index (the plan guard has no pair rule)
            after = self.sup._windows[move.robot].get(move.target, self.table.n)
            for c in after.guarded or ():
                self.ahead.setdefault(c, set()).add(move.robot)
        return True

    def _commit(self, move: Move) -> bool:
        assert self.order is not None
        plan = self.order.check(move.robot, move.target)
        if plan is None:
            for y in self.order.last_waits:
                self.guard_waits.setdefault(y, set()).add(move.robot)
            return False
        self.order.apply(plan)
        return True

    def done(self, rid: int) -> set[int]:
        """The move of ``rid`` under way has ended: it fires at q."""
        move = self.under_way.pop(rid)
        for c in (move.src, move.dst):
            if self.held.get(c) == rid:
                del self.held[c]
        after = self.sup._windows[rid].get(move.target, self.table.n) if self.plan is None else None
        for c in after.guarded or () if after is not None else ():
            got = self.ahead.get(c)
            if got is not None:
                got.discard(rid)
                if not got:
                    del self.ahead[c]
        woken = self._fire(move)
        woken |= self.pair_waits.pop(rid, set())
        return woken

    def _fire(self, move: Move) -> set[int]:
        """The move fires at q: the robots to ask again (with ``guard plan``
        only the mover and the next visitor of the cell it left can have a
        step the order allows now)."""
        self.state[move.robot] = move.target
        woken = self.table.move(move.robot, move.target) | self.floor.ended(move.robot, move.dst)
        if self.plan is not None:
            woken = {move.robot}
            nxt = self.plan.ended(move.robot, move.source, move.target)
            if nxt is not None:
                woken.add(nxt)
        return woken


@dataclass(frozen=True)
class ParallelRun:
    """How a parallel run ended: ``outcome`` (``delivered``, ``blocked`` or
    ``stopped``), the ticks it took, every robot's final model state, and the
    typed trace (one record per event, in the order the moves ended, with
    its tick, seconds and local supervisor sizes; snapshots of every robot's
    cell every ``snapshot_every`` events)."""

    outcome: str
    ticks: int
    state: dict[int, int]
    trace: Trace
    setup_seconds: float = 0.0  # the dispatcher's start (with ``guard plan``: the plan)


def run_parallel(
    sup: OnlineSupervisor,
    start: tuple[int, ...] | None = None,
    on_event: Callable[[FiredEvent], None] | None = None,
    max_ticks: int | None = None,
    sink: Callable[[str], None] | None = None,
    keep: bool = True,
    snapshot_every: int = SNAPSHOT_EVERY,
    clock: Callable[[], float] = time.perf_counter,
) -> ParallelRun:
    """Run ``sup`` with robots moving at once (see the module docstring).

    The run keeps no global state per event: its trace records each event
    (:class:`~.trace.TraceBuilder`; ``sink`` gets each JSON line as it is
    made, ``keep=False`` keeps no records in memory); ``clock`` measures each
    decision's seconds (wall time by default; ``time.process_time`` for the
    CPU seconds of this process on a loaded machine)."""
    t0 = time.perf_counter()
    d = Dispatcher(sup, start, clock)
    setup = time.perf_counter() - t0
    dist = {r: moves_to_marker(rm.automaton.delta, rm.automaton.marked) for r, rm in d.models.items()}
    if sup.settings.choice == "late":
        d.late = LateRule(d.models, dist, d.exempt)
    header = Header(
        d.ids,
        sup.cells(tuple(d.state[r] for r in d.ids)),
        _plain(sup.settings.summary()),
        snapshot_every=snapshot_every,
    )
    trace = TraceBuilder(header, sink, keep)

    def priority(r: int) -> tuple[int, ...]:
        if d.late is not None:
            return d.late.key(r, d.state[r], tick)
        return (-dist[r][d.state[r]], r)

    d.floor.key = priority  # robots waiting to enter, asked again best first

    def record(ev: FiredEvent) -> None:
        m = ev.move
        trace.event(m.label, m.robot, m.dst, tick=m.tick, seconds=ev.seconds, sizes=ev.sizes, note=m.note)
        if on_event:
            on_event(ev)

    spent: dict[int, float] = {r: 0.0 for r in d.ids}
    started: list[tuple[Move, tuple[int, ...], float]] = []
    tick = 0
    woken = {r for r in d.ids if d.idle(r)}

    def ended(outcome: str) -> ParallelRun:
        reason = d.why_stuck if outcome == "blocked" else None
        return ParallelRun(outcome, tick, dict(d.state), trace.end(outcome, reason), setup)

    while True:
        _decide(d, woken, tick, priority, spent, started, record)
        if not d.under_way:
            if d.all_delivered():
                return ended("delivered")
            d.hold = False  # everyone once more, no robot held off
            _decide(d, {r for r in d.ids if d.idle(r)}, tick, priority, spent, started, record)
            d.hold = True
            if not d.under_way and not _rescue(d, tick, spent, started, record):
                return ended("delivered" if d.all_delivered() else "blocked")
        if max_ticks is not None and tick >= max_ticks:
            return ended("stopped")
        tick += 1
        woken = d.late.held_off() if d.late is not None else set()
        for move, sizes, dt in started:
            if move.robot in d.under_way:
                t1 = d.clock()
                woken |= d.done(move.robot)
                _record(move, sizes, spent, dt + d.clock() - t1, record)
        started.clear()


def _decide(
    d: Dispatcher,
    woken: set[int],
    tick: int,
    priority: Callable[[int], tuple[int, ...]],
    spent: dict[int, float],
    started: list[tuple[Move, tuple[int, ...], float]],
    record: Callable[[FiredEvent], None],
) -> None:
    heap = [(priority(r), r) for r in woken if d.idle(r)]
    heapq.heapify(heap)
    queued = {r for _, r in heap}
    while heap:
        _, r = heapq.heappop(heap)
        queued.discard(r)
        if not d.idle(r):
            continue
        t0 = d.clock()
        d.woken = set()
        move = None
        planned = d.plan is not None  # sizes only for a step that may start (most asks find none)
        sizes = () if planned else tuple(s.size for s in d.table.supervisors_of(r))
        for label in d.candidates(r):
            m = d.may_start(r, label, tick)
            if m is None:
                continue
            if planned:
                sizes = tuple(s.size for s in d.table.supervisors_of(r))  # at q, before the move
            if d.start(m):
                move = m
                break
        if move is None and not planned:
            move = d.local_rescue(r, tick)
        if d.late is not None and move is None:
            d.late.waits(r, d.state[r], tick)
        dt = d.clock() - t0
        if move is None:
            spent[r] += dt
        elif d.instant(move):
            _record(move, sizes, spent, dt, record)
        else:
            started.append((move, sizes, dt))
        for y in d.woken:
            if y not in queued and d.idle(y):
                heapq.heappush(heap, (priority(y), y))
                queued.add(y)


def _record(
    move: Move, sizes: tuple[int, ...], spent: dict[int, float], dt: float, record: Callable[[FiredEvent], None]
) -> None:
    seconds = spent[move.robot] + dt
    spent[move.robot] = 0.0
    record(FiredEvent(move, seconds, sizes))


def _rescue(
    d: Dispatcher,
    tick: int,
    spent: dict[int, float],
    started: list[tuple[Move, tuple[int, ...], float]],
    record: Callable[[FiredEvent], None],
) -> bool:
    """Nothing may start: the first robot of the completion order takes a step."""
    if d.order is None or d.sup.settings.guard != "rescue":
        return False
    c = d.order.completion()
    if not c.possible or c.first_move is None:
        return False
    rid, label = c.first_move
    rm = d.models[rid]
    s = d.state[rid]
    t = rm.automaton.delta[s][label]
    move = Move(rid, label, s, t, rm.cells[s], rm.cells[t], tick, note=f"rescue: robot {rid} moves on toward delivery")
    t0 = d.clock()
    d.woken = set()
    sizes = tuple(s.size for s in d.table.supervisors_of(rid))
    ok = d.start(move)
    if ok and not d.instant(move):
        started.append((move, sizes, d.clock() - t0))
    elif ok:
        _record(move, sizes, spent, d.clock() - t0, record)
    return ok


def _plain(settings: Mapping[str, object]) -> tuple[tuple[str, Scalar], ...]:
    """The settings a trace header holds (plain values)."""
    out: list[tuple[str, Scalar]] = []
    for k, v in settings.items():
        out.append((k, v if v is None or isinstance(v, (str, int, float, bool)) else str(v)))
    return tuple(out)
