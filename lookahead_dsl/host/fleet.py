"""The fleet as the host sees it, and which moves to permit now.

:class:`Fleet` holds the online supervisor, every robot's automaton state
(the state after the events fired so far: an event fires on ``done``), the
permits outstanding, and the robots removed (their cells become obstacles,
the others are replanned around them: :meth:`Fleet.remove`).  It never
touches the network or the log: the server asks it to *check* a report
(``check_done`` ...), logs the report, then *applies* it (``apply_done``
...); replaying a log through the same ``apply_*`` methods rebuilds the same
fleet.

Which moves are permitted at once (:meth:`Fleet.propose`) is the rule of
the spec's reading, in :mod:`.moves`; rule 3 (no obstacle, no mutex rule
broken with the cells the others hold, a zone's included) is :meth:`Fleet.free`.  What a report costs the host itself
does not grow with the fleet: the fleet keeps the permits under way, the
cells held and the robots still to deliver as the reports come in.

docs/host.md explains why this keeps the fleet safe and unstranded.
"""

from __future__ import annotations

import hmac
from dataclasses import dataclass, field
from typing import Container, Iterable, Mapping, NotRequired, TypedDict

from ..diagnostics import DiagnosticError
from ..online.changes import ChangeApplier
from ..online.policy import ChoicePolicy, moves_to_marker
from ..online.supervisor import OnlineSupervisor
from ..semantics.model import Lookahead, Model, Robot
from ..semantics.options import Guard
from ..warehouse.robots import robot_models
from . import protocol
from .journal import Record
from .moves import moves_rule

# The fault after which a move may be permitted again (the robot did not take it).
RETRY_FAULTS = frozenset({"busy"})
# Faults of a robot that refused a permit standing on its cell; after any other
# reason (``lost line``, or one this host does not know) it may be between cells.
REFUSED_FAULTS = frozenset({"wrong cell", "bad permit"})
# The host's blocking guard when the spec's lookahead line names none.
SERVE_GUARD: Guard = "rescue"


def serve_guard(lookahead: Lookahead) -> Guard:
    """The guard the host uses by default: the spec's when its lookahead line
    names one (``guard off`` included), else ``rescue``."""
    return lookahead.guard if "guard" in lookahead.written else SERVE_GUARD


@dataclass(frozen=True)
class Permit:
    """One permitted move of one robot."""

    robot: int
    seq: int
    event: int
    direction: str
    src: int
    dst: int

    def message(self) -> protocol.PermitMessage:
        return protocol.permit(self.seq, self.event, self.direction, self.src, self.dst)

    def record(self) -> Record:
        return Record.make(
            "permit",
            robot=self.robot,
            seq=self.seq,
            event=self.event,
            dir=self.direction,
            **{"from": self.src, "to": self.dst},
        )

    @classmethod
    def of_record(cls, rec: Record) -> Permit:
        return cls(rec["robot"], rec["seq"], rec["event"], rec["dir"], rec["from"], rec["to"])


@dataclass
class Slot:
    """One robot's bookkeeping: sequence numbers, the permit under way, its status."""

    robot: int
    token: str | None
    issued: int = 0  # highest seq issued
    finished: int = 0  # highest seq done or faulted
    acked: int = 0
    outstanding: Permit | None = None
    heading: str = "south"
    status: str = "active"  # "active", "waiting" (not arrived yet), "removed"
    cell: int = 0  # last known cell (kept for removed robots)
    history: list[int] = field(default_factory=list)  # events fired


# The live view's state.json (docs/host.md): what Fleet.snapshot gives, and
# what the server adds (who is connected, the outcome once there is one).


class RobotSnapshot(TypedDict):
    robot: int
    cell: int
    status: str
    moving_to: int | None
    heading: str
    delivered: bool
    events: int


class GridSnapshot(TypedDict):
    rows: int
    cols: int
    waiting: int
    delivery: int


class Snapshot(TypedDict):
    grid: GridSnapshot | None
    racks: list[int]
    obstacles: list[int]
    robots: list[RobotSnapshot]
    events_fired: int
    connected: NotRequired[list[int]]
    outcome: NotRequired[str | None]


class Fleet:
    """The run's state, kept so that one report costs the host the same whatever
    the fleet's size: the permits under way (:attr:`moving`), the cells held
    (:attr:`holders`), the robots not yet delivered and the robot of each event
    are kept up to date as reports come in, and rebuilt only when the spec
    changes or a robot is removed.  Which moves to permit is the
    :attr:`rule`'s (:mod:`.moves`): the one for the spec's reading."""

    def __init__(
        self,
        model: Model,
        supervisor: OnlineSupervisor | None = None,
        guard: str | None = None,
        max_moving: int | None = None,
    ) -> None:
        """``guard``: the blocking guard (None: :func:`serve_guard` of the spec)."""
        self.model = model
        self.max_moving = max_moving  # None: as many as the rules allow
        self.sup = supervisor or OnlineSupervisor(
            model, robot_models(model), guard=guard or serve_guard(model.lookahead)
        )
        self.changes = ChangeApplier(self.sup, model.changes)
        self.slots: dict[int, Slot] = {}
        for robot in model.robots:
            self._add_slot(robot, "active")
        for change in model.changes:
            if change.kind == "arrive" and change.robot is not None and change.robot.id not in self.slots:
                self._add_slot(change.robot, "waiting")
        self.state: dict[int, int] = dict(zip(self.sup.robot_ids, self.sup.initial_state()))
        for rid in self.state:
            self.slots[rid].cell = self._cell_of(rid, self.state[rid])
        self.fired = 0
        self.replan_after_move: set[int] = set()  # moving when a robot was removed
        self.policy = ChoicePolicy(self.sup.settings.choice, self.sup.settings.seed)
        self.last_reason: str | None = None
        self.moving: dict[int, Permit] = {}  # robot -> its permit outstanding
        self.holders: dict[int, int] = {}  # cell -> the robot holding it (exempt cells left out)
        self.undelivered: set[int] = set()
        self.version = 0  # bumped whenever the state q or the robot models change
        self._owner: dict[int, int] = {}  # event -> robot
        self._left: dict[int, list[int]] = {}  # robot -> moves to delivery, by state
        self._reindex()
        self.rule = moves_rule(self)

    def _add_slot(self, robot: Robot, status: str) -> None:
        wh = self.model.warehouse
        self.slots[robot.id] = Slot(robot.id, robot.token, status=status, cell=wh.waiting if wh is not None else 0)

    def _reindex(self) -> None:
        """Rebuild what the reports keep up to date (after a change of the spec or
        a removal: the states, the models or the obstacles changed)."""
        self.version += 1
        sup = self.sup
        self._owner = {lab: rid for rid in sup.robot_ids for lab in sup.robot_model(rid).automaton.events}
        self._left.clear()
        self.holders = {}
        for rid in self.state:
            self._hold(self.cell(rid), rid)
        for p in self.moving.values():
            self._hold(p.dst, p.robot)
        self.undelivered = {rid for rid, s in self.state.items() if s not in sup.robot_model(rid).automaton.marked}

    def _hold(self, cell: int, rid: int) -> None:
        if not self.exempt(cell):
            self.holders[cell] = rid

    def _release(self, cell: int, rid: int) -> None:
        if self.holders.get(cell) == rid:
            del self.holders[cell]

    # -- questions ------------------------------------------------------------

    def known(self, rid: int) -> bool:
        return rid in self.slots

    def token_ok(self, rid: int, token: str) -> bool:
        want = self.slots[rid].token
        if want is None or want == "":
            return True
        return hmac.compare_digest(token.encode("utf-8", "surrogatepass"), want.encode("utf-8"))

    def _cell_of(self, rid: int, s: int) -> int:
        return self.sup.robot_model(rid).cells[s]

    def cell(self, rid: int) -> int:
        """Where robot ``rid`` stands as far as the fired events say."""
        if rid in self.state:
            return self._cell_of(rid, self.state[rid])
        return self.slots[rid].cell

    def global_state(self) -> tuple[int, ...]:
        return tuple(self.state[r] for r in self.sup.robot_ids)

    def outstanding(self) -> list[Permit]:
        return list(self.moving.values())

    def exempt(self, cell: int) -> bool:
        return cell in self.sup.mutex.exempt

    def held(self) -> list[tuple[int, int]]:
        """(robot, cell) for every cell a robot stands on or is moving into."""
        return [(r, c) for c, r in self.holders.items()]

    def held_by(self, rid: int) -> set[int]:
        """The cells robot ``rid`` holds: where it stands, and its target while moving."""
        p = self.slots[rid].outstanding
        return {self.cell(rid)} | ({p.dst} if p is not None else set())

    def robot_of(self, label: int) -> int | None:
        return self._owner.get(label)

    def moves_left(self, rid: int) -> int:
        """The fewest moves robot ``rid`` still has to make to be delivered."""
        left = self._left.get(rid)
        if left is None:
            a = self.sup.robot_model(rid).automaton
            left = self._left[rid] = moves_to_marker(a.delta, a.marked)
        return left[self.state[rid]]

    def delivered(self) -> bool:
        return bool(self.state) and not self.undelivered

    def changes_due(self) -> bool:
        todo = self.changes.todo
        return bool(todo) and todo[0].step <= self.fired

    def change_ready(self) -> bool:
        """A change of the spec should be applied now: due (or everything else is
        delivered), and no move is under way (changes apply between moves)."""
        if not self.changes.pending or self.moving:
            return False
        return self.changes_due() or self.delivered() or not self.state

    # -- decisions --------------------------------------------------------------

    def propose(self, ready: Container[int]) -> list[Permit]:
        """The permits to send now to robots in ``ready`` (not yet issued)."""
        if self.changes_due() or not self.state:
            return []
        return self.rule.propose(ready)

    def wake(self, rid: int) -> None:
        """Robot ``rid`` can take permits again (it said hello): ask about it."""
        self.rule.wake(rid)

    def free(self, rid: int, cell: int, taken: Mapping[int, int] = {}) -> bool:
        """Rule 3: robot ``rid`` may be permitted into ``cell`` (``taken``: cells
        of permits chosen but not yet issued)."""
        if self.exempt(cell):
            return True
        if cell in self.sup.obstacles:
            return False
        if self.sup.mutex.uniform:  # one robot a cell: only the cell's holders count
            return all(other in (None, rid) for other in (self.holders.get(cell), taken.get(cell)))
        taken_too = [(r, c) for c, r in taken.items() if not self.exempt(c)]
        return not self.sup.mutex.crowds(rid, cell, self.held() + taken_too)

    def permit(self, rid: int, event: int, src: int, dst: int) -> Permit:
        """The next permit of robot ``rid`` for ``event``."""
        return Permit(rid, self.slots[rid].issued + 1, event, self.sup.robot_model(rid).direction[event], src, dst)

    def outcome(self) -> str | None:
        """ "delivered", "blocked", or None while the run goes on."""
        if self.moving or self.changes_due():
            return None
        if self.delivered() or not self.state:
            return None if self.changes.pending else "delivered"
        why = self.rule.blocked()
        if why is None:
            return None
        self.last_reason = why
        return "blocked"

    # -- reports: check (before logging), apply (after) ---------------------------

    def check_ack(self, rid: int, seq: int) -> str | None:
        """None if the ack is new and fits; else why it is ignored."""
        slot = self.slots[rid]
        if seq > slot.issued:
            return f"ack for seq {seq}, never issued"
        if seq <= slot.acked or seq <= slot.finished:
            return f"duplicate ack {seq}"
        return None

    def apply_ack(self, rid: int, seq: int) -> None:
        self.slots[rid].acked = max(self.slots[rid].acked, seq)

    def check_done(self, rid: int, seq: int, cell: int) -> str | None:
        slot = self.slots[rid]
        if seq <= slot.finished:
            return f"duplicate done {seq}"
        p = slot.outstanding
        if p is None or seq != p.seq:
            return f"done for seq {seq}, not the permit outstanding"
        if cell != p.dst:
            return f"done {seq} at cell {cell}, the permit goes to {p.dst}"
        return None

    def apply_done(self, rid: int, seq: int) -> Permit:
        """Fire the event of permit ``seq``; returns the permit."""
        slot = self.slots[rid]
        p = slot.outstanding
        assert p is not None and p.seq == seq
        automaton = self.sup.robot_model(rid).automaton
        self.state[rid] = t = automaton.delta[self.state[rid]][p.event]
        slot.outstanding = None
        del self.moving[rid]
        self._release(p.src, rid)
        if t in automaton.marked:
            self.undelivered.discard(rid)
        self.version += 1
        slot.finished = seq
        slot.acked = max(slot.acked, seq)
        slot.heading = p.direction
        slot.cell = p.dst
        slot.history.append(p.event)
        self.fired += 1
        self.rule.fired(p)
        if rid in self.replan_after_move:
            self.replan_after_move.discard(rid)
            self._replan(self.changes.blocked, keep=set(self.state) - {rid})
        return p

    def check_fault(self, rid: int, seq: int) -> str | None:
        slot = self.slots[rid]
        if seq <= slot.finished:
            return f"duplicate fault {seq}"
        if slot.outstanding is None or seq != slot.outstanding.seq:
            return f"fault for seq {seq}, not the permit outstanding"
        return None

    def apply_fault(self, rid: int, seq: int, reason: str) -> str:
        """Record a fault; returns "retry" (the move may be permitted again) or "failed"
        (the robot is removed: its cell, or both cells unless it refused the permit)."""
        slot = self.slots[rid]
        p = slot.outstanding
        assert p is not None and p.seq == seq
        slot.outstanding = None
        del self.moving[rid]
        slot.finished = seq
        if reason in RETRY_FAULTS:
            if p.dst != p.src:
                self._release(p.dst, rid)
            self.rule.refused(p)
            return "retry"
        cells = (p.src,) if reason in REFUSED_FAULTS else (p.src, p.dst)
        self.remove(rid, cells)
        return "failed"

    def issue(self, p: Permit) -> None:
        slot = self.slots[p.robot]
        assert p.seq == slot.issued + 1 and slot.outstanding is None
        slot.issued = p.seq
        slot.outstanding = p
        self.moving[p.robot] = p
        self._hold(p.dst, p.robot)
        self.rule.issued(p)

    def remove(self, rid: int, cells: Iterable[int] | None = None) -> None:
        """Take ``rid`` out of the run; ``cells`` (default: the cells it holds) become obstacles."""
        slot = self.slots[rid]
        if slot.status == "removed" or rid not in self.state:
            slot.status = "removed"
            return
        if cells is None:
            cells = [self.cell(rid)] + ([slot.outstanding.dst] if slot.outstanding else [])
        slot.cell = self.cell(rid)
        slot.outstanding = None
        self.moving.pop(rid, None)
        slot.status = "removed"
        del self.state[rid]
        self.sup.remove_robot(rid)
        self.replan_after_move.discard(rid)
        moving = set(self.moving)
        self._replan({c for c in cells if not self.exempt(c)}, keep=moving)
        self.replan_after_move |= moving

    def _replan(self, cells: Iterable[int], keep: Iterable[int]) -> None:
        """Make ``cells`` obstacles; the robots not in ``keep`` whose way they were
        are replanned around them (the spec's change handling).  A moving robot
        is kept: its permit's event must still fire in its model."""
        q = self.changes.block(cells, self.global_state(), keep)
        self.state = dict(zip(self.sup.robot_ids, q))
        self._reindex()
        self.rule.reset()

    def apply_changes(self) -> tuple[str, ...]:
        """Apply the spec's changes that are due (or the next one when all are delivered)."""
        ids = self.sup.robot_ids
        q = tuple(self.state[r] for r in ids)
        if self.changes_due():
            q, what = self.changes.apply(self.fired, q)
        else:
            q, what = self.changes.skip_to_next(q), ("next change brought forward",)
        self.state = dict(zip(self.sup.robot_ids, q))
        for rid, slot in self.slots.items():
            if rid in self.state and slot.status == "waiting":
                slot.status = "active"
            elif rid not in self.state and slot.status == "active":
                slot.status = "removed"
        self._reindex()
        self.rule.reset()
        return what

    # -- views ------------------------------------------------------------------

    def snapshot(self) -> Snapshot:
        """The run as plain data, for the live view."""
        wh = self.model.warehouse
        robots: list[RobotSnapshot] = []
        for rid in sorted(self.slots):
            slot = self.slots[rid]
            p = slot.outstanding
            robots.append(
                {
                    "robot": rid,
                    "cell": self.cell(rid),
                    "status": slot.status,
                    "moving_to": p.dst if p else None,
                    "heading": slot.heading,
                    "delivered": rid in self.state and self.state[rid] in self.sup.robot_model(rid).automaton.marked,
                    "events": len(slot.history),
                }
            )
        return {
            "grid": {"rows": wh.rows, "cols": wh.cols, "waiting": wh.waiting, "delivery": wh.delivery_cell}
            if wh
            else None,
            "racks": sorted(wh.rack_cells) if wh else [],
            "obstacles": sorted(self.sup.obstacles),
            "robots": robots,
            "events_fired": self.fired,
        }

    # -- replay -------------------------------------------------------------------

    def replay(self, rec: Record) -> str | None:
        """Apply one durable log record (``--resume``); if it does not fit the run
        as replayed so far, nothing is applied and the answer says why."""
        why = self.misfit(rec)
        if why is not None:
            return why
        kind, rid = rec.kind, int(rec.get("robot") or 0)
        if kind == "permit":
            self.issue(Permit.of_record(rec))
        elif kind == "ack":
            self.apply_ack(rid, rec["seq"])
        elif kind == "done":
            self.apply_done(rid, rec["seq"])
        elif kind == "fault":
            self.apply_fault(rid, rec["seq"], rec["reason"])
        elif kind == "remove":
            self.remove(rid, rec.get("cells"))
        elif kind == "change":
            try:
                self.apply_changes()
            except DiagnosticError:
                pass  # as when it was first applied: the change is used up
        return None

    def misfit(self, rec: Record) -> str | None:
        """Why the durable record ``rec`` cannot have been written at this point of
        the run, or None: the same checks the server made before logging it."""
        kind = rec.kind
        if "robot" in rec.fields and not self.known(rec["robot"]):
            return f"robot {rec['robot']} is not a robot of the spec"
        if kind == "permit":
            return self._permit_misfit(Permit.of_record(rec))
        if kind == "ack":
            return self.check_ack(rec["robot"], rec["seq"])
        if kind == "done":
            p = self.slots[rec["robot"]].outstanding
            why = self.check_done(rec["robot"], rec["seq"], rec["cell"])
            if why is None and p is not None and (rec["event"] != p.event or rec["count"] != self.fired + 1):
                why = f"done {rec['seq']} names event {rec['event']} and count {rec['count']}"
            return why
        if kind == "fault":
            return self.check_fault(rec["robot"], rec["seq"])
        if kind == "change" and not self.change_ready():
            return "a change of the spec while none is due or a move is under way"
        return None

    def _permit_misfit(self, p: Permit) -> str | None:
        slot = self.slots[p.robot]
        if slot.status != "active" or p.robot not in self.state:
            return f"a permit for robot {p.robot}, which is not in the run"
        if slot.outstanding is not None or p.seq != slot.issued + 1:
            return f"permit {p.seq} for robot {p.robot}, whose next permit is {slot.issued + 1}"
        rm = self.sup.robot_model(p.robot)
        t = rm.automaton.delta[self.state[p.robot]].get(p.event)
        if t is None or (p.src, p.dst, p.direction) != (
            rm.cells[self.state[p.robot]],
            rm.cells[t],
            rm.direction[p.event],
        ):
            return (
                f"permit {p.seq} of robot {p.robot}: no move {p.src} -> {p.dst} by event {p.event} from where it stands"
            )
        return None
