"""The online limited-lookahead supervisor: one decision per global state.

:class:`OnlineSupervisor` holds the robot models and the settings and
answers :meth:`~OnlineSupervisor.decide` for any global state (a tuple of
robot-automaton states, one per robot in :attr:`~OnlineSupervisor.robot_ids`
order).  A decision computes each robot's window, splits the robots into
independent groups by the conflict graph over window cells, builds each
group's G(q) with K(q) inside it, synthesizes SUP(q) and returns gamma(q).
Group supervisors are cached by (robot, state) so that after one event only
the groups the moving robot belongs to are recomputed.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from math import prod
from typing import Any, Iterable, Mapping, Sequence

from ..automata import BudgetExceeded
from ..semantics.model import Model
from .admit import enters, on_grid
from .blocking import Completion, describe_completion, explain_empties
from .conflicts import MutexTable, conflict_groups
from .guard import CompletionGuard
from .local import LocalTable, Shapes
from .modular import local_decision, local_pair_safe
from .plan import Plan, PlanError
from .product import horizon_product, window_product
from .robot import Placement, RobotAutomaton, RobotModels, initial_state
from .settings import Settings
from .synthesis import GroupSupervisor, supervise
from .window import Window, WindowCache

# Group supervisors kept for reuse: consecutive states share all groups but
# the moving robot's, so a few hundred suffice; a large cache of products
# only feeds the garbage collector.
_GROUP_CACHE = 256


@dataclass(frozen=True)
class Decision:
    """The control action at one global state, with the numbers behind it."""

    state: tuple[int, ...]  # robot-automaton states, in robot_ids order
    cells: tuple[int, ...]
    robot_ids: tuple[int, ...]
    enabled: tuple[int, ...]
    supervisor_states: int
    group_supervisor_states: tuple[int, ...]
    groups: tuple[tuple[int, ...], ...]
    window_states: tuple[int, ...]
    collisions: tuple[tuple[int, tuple[int, int]], ...]  # (cell, (robot, robot))
    lookahead: int
    reason: str | None = None  # why nothing is enabled
    robots_involved: tuple[int, ...] = ()
    note: str | None = None  # "rescue", "grown to N=4", ...
    delivered: bool = False
    supervisors: tuple[GroupSupervisor, ...] = field(default=(), compare=False, repr=False)


class OnlineSupervisor:
    """The paper's multi-agent online supervisor over a warehouse model.

    ``robot_models`` maps robot id to a robot model (a :class:`.RobotAutomaton`:
    ``automaton``, ``cells``, ``state_of``, ...), or lists them; by default
    the warehouse compiler builds them.  Keyword
    overrides are :class:`Settings` fields (``n=4``, ``reading=...``).
    """

    def __init__(
        self,
        model: Model,
        robot_models: RobotModels | None = None,
        **overrides: Any,
    ) -> None:
        self.model = model
        self.settings = Settings.of(model.lookahead, **overrides)
        self.mutex = MutexTable.of_model(model)
        if self.settings.reading == "local" and any(r.whole or r.capacity > 1 for r in self.mutex.rules):
            raise ValueError(
                "the local reading has one local supervisor per cell, and a zone rule (capacity K "
                "over several cells) is not one: use the window or horizon reading"
            )
        self.obstacles: frozenset[int] = frozenset()
        self._models: dict[int, RobotAutomaton] = {}
        self._windows: dict[int, WindowCache] = {}
        self._sups: OrderedDict[tuple, GroupSupervisor] = OrderedDict()
        self.guard = CompletionGuard(self.mutex)
        self._plan: Plan | None = None  # ``guard plan``'s, made when first asked
        self._unc: frozenset[int] | None = None
        self._owner: dict[int, int] | None = None  # event -> robot, built when first asked
        self._pair_groups: tuple[Decision, dict[int, GroupSupervisor]] | None = None
        self._shapes = Shapes(self.settings.attitude)
        self._tables: dict[int, LocalTable] = {}
        for rm in _as_models(model, robot_models):
            self._install(rm)

    # -- robots ---------------------------------------------------------------

    @property
    def robot_ids(self) -> tuple[int, ...]:
        return tuple(sorted(self._models))

    def robot_model(self, rid: int) -> RobotAutomaton:
        return self._models[rid]

    def _install(self, rm: RobotAutomaton) -> None:
        self._models[rm.robot] = rm
        self._windows[rm.robot] = WindowCache(rm.robot, rm.automaton, rm.cells, self.mutex.cells_of)
        self.guard.install(rm)
        self._sups.clear()
        self._tables.clear()
        self._plan = None
        self._unc = None
        self._owner = None

    def replace_robot(self, rm: RobotAutomaton) -> None:
        """Add a robot model, or replace the one with the same robot id."""
        self._install(rm)

    def remove_robot(self, rid: int) -> None:
        del self._models[rid]
        del self._windows[rid]
        self.guard.remove(rid)
        self._sups.clear()
        self._tables.clear()
        self._plan = None
        self._unc = None
        self._owner = None

    def set_obstacles(self, cells: Iterable[int]) -> None:
        """Cells no robot may enter (failed robots left standing, blocked cells)."""
        self.obstacles = frozenset(cells)
        self.guard.obstacles = self.obstacles
        self._sups.clear()
        self._tables.clear()
        self._plan = None

    @property
    def uncontrollable(self) -> frozenset[int]:
        """The uncontrollable events of all robots."""
        if self._unc is None:
            self._unc = frozenset(lab for rm in self._models.values() for lab in rm.automaton.uncontrollable)
        return self._unc

    def local_table(self, n: int | None = None) -> LocalTable:
        """The local supervisors of the ``local`` reading at lookahead ``n``
        (kept from call to call: :meth:`LocalTable.sync` moves it to a state)."""
        n = n or self.settings.n
        table = self._tables.get(n)
        if table is None:
            unc = {r: rm.automaton.uncontrollable for r, rm in self._models.items()}
            table = self._tables[n] = LocalTable(
                self.robot_ids, self._windows, unc, self.mutex, self.obstacles, self._shapes, n
            )
        return table

    # -- states ---------------------------------------------------------------

    def initial_state(self) -> tuple[int, ...]:
        return tuple(initial_state(self._models[r]) for r in self.robot_ids)

    def state_at(self, entries: Sequence[Placement]) -> tuple[int, ...]:
        """The global state with the robots at ``entries`` (one per robot, in order).

        An entry is a cell (0 waiting, the delivery cell delivered), ``"cell:n"``
        or ``(cell, n)`` for the n-th occurrence along the robot's tasks.
        Raises ``ValueError`` naming the robot for a wrong count, a cell off
        the robot's paths or a bare cell that occurs more than once; every
        problem of ``entries`` at once (:class:`PlacementError`, a ``ValueError``).
        """
        ids = self.robot_ids
        problems = []
        if len(entries) != len(ids):
            problems.append(f"expected {len(ids)} cells (robots {', '.join(map(str, ids))}), got {len(entries)}")
        out = []
        for rid, entry in zip(ids, entries):
            try:
                cell, occ = _entry(entry)
                out.append(self._models[rid].state_of(cell, occ))
            except ValueError as exc:
                msg = str(exc)
                problems.append(msg if f"robot {rid}" in msg else f"robot {rid}: {msg}")
        if problems:
            raise PlacementError(problems)
        return tuple(out)

    def cells(self, state: Sequence[int]) -> tuple[int, ...]:
        return tuple(self._models[r].cells[s] for r, s in zip(self.robot_ids, state))

    def step(self, state: Sequence[int], label: int) -> tuple[int, ...]:
        """The global state after ``label`` (``ValueError`` if no robot has it there)."""
        out = list(state)
        for k, r in enumerate(self.robot_ids):
            t = self._models[r].automaton.delta[state[k]].get(label)
            if t is not None:
                out[k] = t
                return tuple(out)
        raise ValueError(f"event {label} is not possible at {self.cells(state)}")

    def delivered(self, state: Sequence[int]) -> bool:
        return all(s in self._models[r].automaton.marked for r, s in zip(self.robot_ids, state))

    def robot_of(self, label: int) -> int | None:
        if self._owner is None:
            self._owner = {lab: r for r in self.robot_ids for lab in self._models[r].automaton.events}
        return self._owner.get(label)

    # -- decisions ------------------------------------------------------------

    def windows(self, state: Sequence[int], n: int | None = None) -> list[Window]:
        n = n or self.settings.n
        return [self._windows[r].get(s, n) for r, s in zip(self.robot_ids, state)]

    def decide(self, state: Sequence[int]) -> Decision:
        """gamma(q) at ``state`` with the settings' reading, attitude, options."""
        state = tuple(state)
        s = self.settings
        d = self._decide_at(state, s.n)
        if not d.enabled and not d.delivered and s.grow > s.n:
            for n in range(s.n + 1, s.grow + 1):
                d2 = self._decide_at(state, n)
                if d2.enabled:
                    d = _with(d2, note=f"lookahead grown to {n}")
                    break
        if s.admit is not None and s.guard != "plan":  # the plan says who enters when
            d = self._admitted(state, d, s.admit)
        if s.guard == "plan" and not d.delivered:
            d = self._planned(state, d)
        elif s.guard != "off" and not d.delivered:
            d = self._guarded(state, d)
        if not d.enabled and not d.delivered and s.guard == "off":
            d = self._diagnose(state, d)
        return d

    def _admitted(self, state: tuple[int, ...], d: Decision, limit: int) -> Decision:
        """``admit K`` (:mod:`.admit`): no move in while K robots are on the grid."""
        off = self.mutex.exempt
        if not d.enabled or on_grid(self.cells(state), off) < limit:
            return d
        pos = {r: k for k, r in enumerate(self.robot_ids)}
        dropped = set()
        for label in d.enabled:
            rid = self.robot_of(label)
            if rid is None or label in self.uncontrollable:
                continue
            rm = self.robot_model(rid)
            s = state[pos[rid]]
            if enters(rm.cells[s], rm.cells[rm.automaton.delta[s][label]], off):
                dropped.add(label)
        if not dropped:
            return d
        keep = tuple(lab for lab in d.enabled if lab not in dropped)
        note = _join(d.note, f"admit {limit}: {limit} robots are on the grid, dropped " + _labels(dropped))
        if keep:
            return _with(d, enabled=keep, note=note)
        why = f"{limit} robots are on the grid (admit {limit}) and none of them has a move"
        return _with(
            d, enabled=(), note=note, reason=why, robots_involved=tuple(sorted(self.robot_of(l) or 0 for l in dropped))
        )

    def _diagnose(self, state: tuple[int, ...], d: Decision) -> Decision:
        """Say whether a halt is a true deadlock (banker's test) or spurious."""
        c = self.completion(state)
        if c.possible:
            why = (
                f"{d.reason}; a delivery is still possible (robots can finish one at a time in "
                f"the order {', '.join(map(str, c.order or ()))}): a longer lookahead (--grow) or "
                "--guard rescue gets past this halt"
            )
            return _with(d, reason=why)
        involved = tuple(sorted(set(d.robots_involved) | set(c.stuck)))
        return _with(d, reason=f"{d.reason}; deadlock: {describe_completion(c)}", robots_involved=involved)

    def _decide_at(self, state: tuple[int, ...], n: int) -> Decision:
        s = self.settings
        if s.reading == "local":
            return local_decision(self, state, n)
        windows = self.windows(state, n)
        ids = self.robot_ids
        split = s.decompose or (s.reading == "window" and s.factor)
        groups = conflict_groups(windows, self.mutex) if split else [ids]
        pos = {r: k for k, r in enumerate(ids)}
        sups = [self._group(tuple(windows[pos[r]] for r in g), n) for g in groups]
        sizes = tuple(g.size for g in sups)
        empty = [g for g in sups if g.size == 0]
        if empty and not s.decompose:
            enabled = tuple(sorted({lab for g in sups for lab in g.enabled if lab in self.uncontrollable}))
        else:
            enabled = tuple(sorted({lab for g in sups for lab in g.enabled}))
        delivered = self.delivered(state)
        reason: str | None = None
        involved: tuple[int, ...] = ()
        if not enabled and not delivered:
            involved, reason = self._why(sups, n)
        collisions = tuple(sorted((c, pair) for g in sups for c, pairs in g.collisions.items() for pair in pairs))
        return Decision(
            state,
            self.cells(state),
            ids,
            enabled,
            prod(sizes),
            sizes,
            tuple(groups),
            tuple(w.size for w in windows),
            collisions,
            n,
            reason,
            involved,
            None,
            delivered,
            tuple(sups),
        )

    def _group(self, windows: tuple[Window, ...], n: int) -> GroupSupervisor:
        s = self.settings
        key = (n, tuple((w.robot, w.states[0]) for w in windows))
        sup = self._sups.get(key)
        if sup is None:
            if s.reading == "window":
                _check_budget(windows, s.budget)
                p = window_product(windows, self.mutex, s.attitude, self.uncontrollable, self.obstacles)
            else:
                p = horizon_product(windows, self.mutex, s.attitude, n, self.uncontrollable, self.obstacles)
            sup = supervise(p, self.uncontrollable)
            if len(self._sups) >= _GROUP_CACHE:
                self._sups.popitem(last=False)  # least recently used
            self._sups[key] = sup
        else:
            self._sups.move_to_end(key)
        return sup

    def _why(self, sups: Sequence[GroupSupervisor], n: int) -> tuple[tuple[int, ...], str]:
        s = self.settings
        empty = [g for g in sups if g.size == 0]
        if empty:
            return explain_empties(empty, n, s.reading, s.attitude)
        stuck = tuple(r for g in sups for r in g.robots)
        return stuck, "no robot has a move inside its window (every robot is at a dead end)"

    def _planned(self, state: tuple[int, ...], d: Decision) -> Decision:
        """``guard plan`` (:mod:`.plan`): the planned steps the plan order
        permits at ``state``; planned afresh when a robot is off the plan."""
        at = dict(zip(self.robot_ids, state))
        plan = self._plan
        unc = self.uncontrollable  # never disabled; one off the plan makes the next decision plan afresh
        if plan is None or any(
            s not in plan.at[r] and s not in self._models[r].automaton.marked for r, s in at.items()
        ):
            try:
                plan = self._plan = Plan(self._models, self.mutex.exempt, at, self.obstacles)
            except PlanError as e:
                self._plan = None
                forced = tuple(lab for lab in d.enabled if lab in unc)
                return _with(d, enabled=forced, reason=None if forced else f"no timed plan: {e}", robots_involved=())
        steps = plan.permitted(at)
        planned = {steps[r] for r in steps}
        enabled = tuple(lab for lab in d.enabled if lab in unc and lab not in planned) + tuple(
            steps[r] for r in self.robot_ids if r in steps
        )
        overridden = [lab for lab in planned if lab not in d.enabled]
        note = d.note
        if overridden:
            note = _join(note, "plan: planned steps the lookahead disables " + _labels(set(overridden)))
        return _with(d, enabled=enabled, reason=None if enabled else d.reason, note=note)

    def _guarded(self, state: tuple[int, ...], d: Decision) -> Decision:
        """Apply the blocking answer: keep events into completable states, or rescue."""
        passing = tuple(lab for lab in d.enabled if self.completion(self.step(state, lab)).possible)
        if passing:
            return (
                d
                if passing == d.enabled
                else _with(
                    d, enabled=passing, note=_join(d.note, "guard dropped " + _labels(set(d.enabled) - set(passing)))
                )
            )
        here = self.completion(state)
        if self.settings.guard == "rescue" and here.possible and here.first_move:
            rid, lab = here.first_move
            return _with(
                d,
                enabled=(lab,),
                reason=None,
                robots_involved=(),
                note=_join(
                    d.note,
                    f"rescue: robot {rid} moves on toward delivery "
                    f"(completion order {', '.join(map(str, here.order or ()))})",
                ),
            )
        if d.enabled:
            why = "every enabled event leads to a state from which no completion order exists"
            return _with(d, enabled=(), reason=why, robots_involved=tuple(self.robot_of(l) or 0 for l in d.enabled))
        if not here.possible:
            return _with(
                d,
                reason=_join(d.reason, describe_completion(here)),
                robots_involved=tuple(sorted(set(d.robots_involved) | set(here.stuck))),
            )
        return d

    def completion(self, state: Sequence[int]) -> Completion:
        """The banker's test at ``state``: an order in which robots finish one at a time."""
        return self.guard.check(self.robot_ids, tuple(state))

    # -- the question the host asks ---------------------------------------------

    def pair_safe(self, decision: Decision, a: int, b: int) -> bool:
        """May moves ``a`` and ``b`` be under way at once at the decision's state q?

        The one rule for concurrent moves (the host permits by it, docs/host.md):
        they are moves of two robots, both in gamma(q), and inside SUP(q) each
        is still possible after the other, in both orders.  Moves of two
        independent groups commute inside the product of their SUPs; a rescue
        move, which lies outside SUP(q), never passes.
        """
        if self.settings.reading == "local":
            return local_pair_safe(self, decision, a, b)  # the local reading's rule (.modular)
        if a not in decision.enabled or b not in decision.enabled:
            return False
        ra, rb = self.robot_of(a), self.robot_of(b)
        if ra is None or rb is None or ra == rb:
            return False
        groups = self._groups_of(decision)
        ga, gb = groups.get(a), groups.get(b)
        if ga is None or gb is None:
            return False
        if ga is not gb:
            return True  # independent groups: the moves commute
        return ga.both_orders(a, b)

    def _groups_of(self, decision: Decision) -> dict[int, GroupSupervisor]:
        """Event -> the first group supervisor of ``decision`` in which it is
        enabled and possible (kept for the last decision asked about)."""
        if self._pair_groups is None or self._pair_groups[0] is not decision:
            groups: dict[int, GroupSupervisor] = {}
            for g in decision.supervisors:
                for lab in g.enabled:
                    if lab not in groups and g.after(lab) is not None:
                        groups[lab] = g
            self._pair_groups = (decision, groups)
        return self._pair_groups[1]


class PlacementError(ValueError):
    """What is wrong with the cells given for the robots, every problem."""

    def __init__(self, problems: Sequence[str]):
        self.problems = tuple(problems)
        super().__init__("; ".join(self.problems))


def _entry(entry: Placement) -> tuple[int, int | None]:
    if isinstance(entry, tuple):
        return int(entry[0]), int(entry[1])
    if isinstance(entry, int):
        return entry, None
    text = str(entry).strip()
    try:
        if ":" in text:
            cell, occ = text.split(":", 1)
            return int(cell), int(occ)
        return int(text), None
    except ValueError:
        raise ValueError(f"{text!r} is not a cell or cell:n") from None


def _check_budget(windows: Sequence[Window], budget: int) -> None:
    size = prod(w.size for w in windows)
    if size > budget:
        ids = ", ".join(str(w.robot) for w in windows)
        who = f"robot {ids}" if len(windows) == 1 else f"robots {ids}"
        raise BudgetExceeded(budget, f"the window product of {who} ({size:,} states at most)")


def _with(d: Decision, **changes: Any) -> Decision:
    from dataclasses import replace

    return replace(d, **changes)


def _join(a: str | None, b: str) -> str:
    return b if not a else f"{a}; {b}"


def _labels(labels: Iterable[int]) -> str:
    return ", ".join(map(str, sorted(labels)))


def _as_models(model: Model, robot_models: RobotModels | None) -> list[RobotAutomaton]:
    if robot_models is None:
        from ..warehouse.robots import robot_models as build_all

        return list(build_all(model))
    if isinstance(robot_models, Mapping):
        return list(robot_models.values())
    return list(robot_models)
