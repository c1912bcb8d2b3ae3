"""Decisions and the pair rule of the ``local`` reading (local modular control).

The ``local`` reading (docs/online.md) replaces the one SUP(q) of a conflict
group by one local supervisor SUP_c(q) per cell c that two windows reach
(:mod:`.local`): gamma(q) is their conjunction, a controllable event of robot
r being enabled when every local supervisor holding r enables it.  Work per
decision follows the robots whose windows meet the moving robot's, not the
transitive conflict groups.

The pair rule for moves in flight (:func:`local_pair_safe`): moves ``a`` and
``b`` may be under way at once at q when

1. they are moves of two robots, both enabled at q by the local supervisors
   (a rescue move, which no local supervisor enabled, never passes);
2. their source and target cells are four distinct cells (waiting and
   delivery aside): a moving robot holds both its cells, so whichever move
   ends first no two robots are ever in one cell;
3. each is still enabled by the local supervisors at the state the other
   leads to: ``a`` in gamma(q.b) and ``b`` in gamma(q.a), so either order
   of ending is a run the reading allows.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

from .local import LocalTable

if TYPE_CHECKING:
    from .supervisor import Decision, OnlineSupervisor


def local_decision(sup: OnlineSupervisor, state: tuple[int, ...], n: int) -> Decision:
    """gamma(q) of the ``local`` reading at ``state`` (before the guard).

    ``group_supervisor_states`` and ``groups`` list the local supervisors by
    cell (|SUP_c(q)| and its robots); ``supervisor_states`` is their sum,
    since the product of many local sizes is not a number anyone reads."""
    from .supervisor import Decision

    if any(rule.whole or rule.capacity > 1 for rule in sup.mutex.rules):
        raise ValueError(
            "the local reading has one local supervisor per cell: a zone rule (capacity K "
            "over several cells) needs the window or horizon reading"
        )
    table = sup.local_table(n)
    table.sync(state)
    ids = sup.robot_ids
    enabled = tuple(sorted({lab for r in ids for lab in table.allowed[r]}))
    local = [table.local[c] for c in sorted(table.local)]
    sizes = tuple(ls.size for ls in local)
    delivered = sup.delivered(state)
    reason: str | None = None
    involved: tuple[int, ...] = ()
    if not enabled and not delivered:
        involved, reason = _why_empty(table, ids)
    windows = tuple(table.windows[r].size for r in ids)
    return Decision(
        state,
        sup.cells(state),
        ids,
        enabled,
        sum(sizes),
        sizes,
        tuple(ls.robots for ls in local),
        windows,
        (),
        n,
        reason,
        involved,
        None,
        delivered,
    )


def _why_empty(table: LocalTable, ids: Sequence[int]) -> tuple[tuple[int, ...], str]:
    empty = sorted({c for c, ls in table.local.items() if ls.outcome.empty})
    if empty:
        robots = tuple(sorted({r for c in empty for r in table.local[c].robots}))
        cells = ", ".join(map(str, empty[:8])) + (" ..." if len(empty) > 8 else "")
        return robots, (
            f"the local supervisors of cell(s) {cells} are empty (robots "
            f"{', '.join(map(str, robots))}: every way inside their windows meets another robot)"
        )
    stuck = tuple(r for r in ids if table.windows[r].succ[0])
    return stuck, "no robot has a move that all its local supervisors enable"


def local_pair_safe(sup: OnlineSupervisor, decision: Decision, a: int, b: int) -> bool:
    """The pair rule of the ``local`` reading at the decision's state (see the
    module docstring)."""
    ra, rb = sup.robot_of(a), sup.robot_of(b)
    if ra is None or rb is None or ra == rb:
        return False
    if a not in decision.enabled or b not in decision.enabled:
        return False
    table = sup.local_table(decision.lookahead)
    table.sync(decision.state)
    if a not in table.allowed[ra] or b not in table.allowed[rb]:
        return False
    ids = sup.robot_ids
    moves = {}
    for rid, label in ((ra, a), (rb, b)):
        rm = sup.robot_model(rid)
        s = decision.state[ids.index(rid)]
        t = rm.automaton.delta[s][label]
        moves[rid] = (t, {rm.cells[s], rm.cells[t]} - sup.mutex.exempt)
    if moves[ra][1] & moves[rb][1]:
        return False
    return a in table.allowed_after(ra, {rb: moves[rb][0]}) and b in table.allowed_after(rb, {ra: moves[ra][0]})
