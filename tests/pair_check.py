"""An independent check of the pair-safety rule for concurrent moves.

SUP(q) comes from the kernel (truncate each robot, sync, cut the clashes out
as K(q), ``supcon``: :func:`lookahead_dsl.online.reference_step`), not from the
online supervisor's group supervisors, and the rule is tried by brute force:
both moves in gamma(q), both possible in SUP(q) at q, and each still possible
after the other, in both orders.  Valid for the monolithic answer (not
``decompose``, where an empty group lets the other groups move).
"""

from __future__ import annotations

from lookahead_dsl.online import OnlineSupervisor, reference_step
from lookahead_dsl.online.supervisor import Decision


class KernelPairs:
    """The brute-force rule at the state of decision ``d``, on the kernel's SUP(q)."""

    def __init__(self, sup: OnlineSupervisor, d: Decision) -> None:
        self.sup, self.d = sup, d
        ref = reference_step(
            [sup.robot_model(r) for r in sup.robot_ids],
            d.state,
            d.lookahead,
            sup.settings.reading,
            sup.settings.attitude,
            sup.mutex,
            sup.obstacles,
        )
        self.sup_q = ref.supervisor

    def safe(self, a: int, b: int) -> bool:
        if a not in self.d.enabled or b not in self.d.enabled:
            return False
        if self.sup.robot_of(a) == self.sup.robot_of(b):
            return False
        g = self.sup_q
        if g is None or g.is_empty() or g.initial is None:
            return False
        q0 = g.initial

        def then(x: int, y: int) -> bool:
            mid = g.delta[q0].get(x)
            return mid is not None and y in g.delta[mid]

        return then(a, b) and then(b, a)


def shared_cell(sup: OnlineSupervisor, d: Decision, a: int, b: int) -> int | None:
    """A cell the two moves (source or target) share where the robots may not meet."""
    ra, rb = sup.robot_of(a), sup.robot_of(b)
    assert ra is not None and rb is not None
    ids = sup.robot_ids
    cells = {}
    for rid, label in ((ra, a), (rb, b)):
        rm = sup.robot_model(rid)
        s = d.state[ids.index(rid)]
        cells[rid] = {rm.cells[s], rm.cells[rm.automaton.delta[s][label]]}
    for cell in sorted(cells[ra] & cells[rb]):
        if sup.mutex.clash(ra, rb, cell):
            return cell
    return None
