"""An independent check of the ``local`` reading and its pair rule, on the kernel.

Each local supervisor SUP_c(q) comes from the kernel (truncate the windows
of the robots whose windows reach cell c, sync, cut "two robots in c" out,
``supcon``: :func:`lookahead_dsl.online.reference_step` with a one-cell
mutex rule), not from the shapes and caches of online/local.py.  gamma(q)
is their conjunction; the pair rule is tried by brute force on it: two
robots, both moves in gamma(q), four distinct cells, and each move in
gamma after the other.  Optimistic attitude, ``window`` marking.
"""

from __future__ import annotations

from lookahead_dsl.automata import is_nonblocking, sync, truncate
from lookahead_dsl.online import OnlineSupervisor, reference_step
from lookahead_dsl.online.conflicts import MutexTable
from lookahead_dsl.semantics.model import Mutex


class KernelLocal:
    """The local supervisors at state ``q`` of ``sup``'s robots, from the kernel."""

    def __init__(self, sup: OnlineSupervisor, q: tuple[int, ...], n: int | None = None) -> None:
        self.sup, self.q = sup, tuple(q)
        self.n = n or sup.settings.n
        ids = sup.robot_ids
        holders: dict[int, list[int]] = {}
        for rid, s in zip(ids, self.q):
            rm = sup.robot_model(rid)
            tr = truncate(rm.automaton, s, self.n)
            reached = {rm.cells[o] for o in tr.original}
            for c in sup.mutex.cells_of(rid, reached) | (reached & sup.obstacles):
                holders.setdefault(c, []).append(rid)
        self.local = {}  # cell -> (robots, the kernel's SUP_c(q))
        for c, robots in sorted(holders.items()):
            if len(robots) < 2 and c not in sup.obstacles:
                continue
            mutex = MutexTable((Mutex(cells=frozenset({c})),), sup.mutex.exempt)
            ref = reference_step(
                [sup.robot_model(r) for r in robots],
                [self.q[ids.index(r)] for r in robots],
                self.n,
                "window",
                "optimistic",
                mutex,
                sup.obstacles & {c},
            )
            self.local[c] = (tuple(robots), ref.supervisor)

    def gamma(self) -> set[int]:
        """The conjunction: a robot's controllable move when every SUP_c holding
        it enables it, its uncontrollable moves always."""
        out = set()
        for rid, s in zip(self.sup.robot_ids, self.q):
            g = self.sup.robot_model(rid).automaton
            for lab in g.delta[s]:
                if not g.events[lab].controllable or all(
                    self._enables(sc, lab) for robots, sc in self.local.values() if rid in robots
                ):
                    out.add(lab)
        return out

    @staticmethod
    def _enables(sc, lab: int) -> bool:
        return sc is not None and not sc.is_empty() and sc.initial is not None and lab in sc.delta[sc.initial]

    def nonconflicting(self) -> bool:
        """The local supervisors' product is nonblocking (then their conjunction
        is the monolithic SUP(q): de Queiroz and Cury's condition)."""
        sups = [sc for _, sc in self.local.values()]
        if any(sc is None or sc.is_empty() for sc in sups):
            return False
        return not sups or is_nonblocking(sync(*sups, name="LOCAL"))


def kernel_local_pair_safe(sup: OnlineSupervisor, q: tuple[int, ...], a: int, b: int) -> bool:
    """The pair rule by brute force on :class:`KernelLocal` at q, q.a and q.b."""
    ra, rb = sup.robot_of(a), sup.robot_of(b)
    if ra is None or rb is None or ra == rb:
        return False
    here = KernelLocal(sup, q).gamma()
    if a not in here or b not in here:
        return False
    ids = sup.robot_ids
    cells = {}
    for rid, lab in ((ra, a), (rb, b)):
        rm = sup.robot_model(rid)
        s = q[ids.index(rid)]
        cells[rid] = {rm.cells[s], rm.cells[rm.automaton.delta[s][lab]]} - sup.mutex.exempt
    if cells[ra] & cells[rb]:
        return False
    return a in KernelLocal(sup, sup.step(q, b)).gamma() and b in KernelLocal(sup, sup.step(q, a)).gamma()
