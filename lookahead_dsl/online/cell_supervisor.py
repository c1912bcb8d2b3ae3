"""SUP_c(q) of one mutual-exclusion cell in closed form, without the product.

The local supervisor of cell c (:mod:`.local`) is the supremal controllable,
nonblocking part of "at most one robot in c" inside the product of the
robots' windows.  When every event is controllable, the attitude is
optimistic and the reading is ``window``, that part is the trim of the
product restricted to the states with at most one robot in c: the states
reachable from q and from which every robot can reach a pending state of its
window, robots taking turns at c.  Whether robots can take turns depends on
few facts about each robot's own state x (c its cell 1, T its pending states):

- ``end``: T can be reached from x; ``out``: at a state outside c;
  ``avoid``: never entering c (x itself outside c); ``leave``: for x in c,
  a state outside c from which T can be reached can be reached;
- from q's side: ``ravoid``: x (outside c) can be reached from q never
  entering c; ``rleave``: for x in c, it can be reached from q through a
  state outside c; and whether q's own state is in c.

Completion from a product state t, robot j being in c (if any): robots that
need not stop in c pass it one after another and the one that must stop in
c (at most one) goes last, so with no robot in c, t can be completed iff
every robot has ``end`` and at most one lacks ``out``.  With j in c: j
finishes first outside c (``out`` of j, and the rule above for the others),
or the others never enter c (``avoid`` of every other, ``end`` of j), or j
steps out of c first and stops in c at the end (``leave`` of j, ``out`` of
every other).  Conversely, in any completing run the robots other than the
one stopping in c end outside c, and if j stops in c while another robot
enters c, j has left c first: so the rule is exact.  Reaching t from q is
the same question backwards (T being q's own state): every state with no
robot in c can be reached, and with j in c, t can be reached iff q's state
of j is outside c, or every other robot has ``ravoid``, or j has
``rleave`` and no other robot's state at q is in c.

So the enabled root edges need one test per edge, and |SUP_c(q)|, the
states both reachable and completable, is a count over the robots' classes
of states (a dynamic programme over robots, per robot in c), exact and
linear in the windows rather than their product.  With c an obstacle no
robot may enter c at all, the robots are independent, and SUP_c(q) is the
product of each robot's trim outside c.

:func:`cell_outcome` is this; tests/test_online_cell.py checks it against
the product and synthesis (:func:`~.product.window_product`,
:func:`~.synthesis.supervise`) on random windows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

# A shape signature (see :func:`.local._signature`): per kept state
# (in c, pending, marked, edges), an edge (target, uncontrollable), a target
# below 0 being the free state of that level.
Signature = tuple[tuple[bool, bool, bool, tuple[tuple[int, bool], ...]], ...]

# classes of a state outside c, by what it can still do
_STUCK, _MUST_STOP, _PASSES, _AVOIDS = 0, 1, 2, 3  # no end / end only in c / out / avoid


@dataclass(frozen=True)
class CellShape:
    """The facts above for every state of one robot's shape."""

    root_in_c: bool
    root_edges: tuple[int, ...]  # target state of each root edge, in order
    in_c: tuple[bool, ...]
    end: tuple[bool, ...]
    out: tuple[bool, ...]
    avoid: tuple[bool, ...]
    leave: tuple[bool, ...]
    outside: dict[tuple[bool, int], int]  # (ravoid, class) -> states outside c
    inside: dict[tuple[bool, bool, bool, bool], int]  # (rleave, end, out, leave) -> states in c
    trim_outside: int  # states outside c reachable and completable never entering c


def closed_form_applies(sig: Signature) -> bool:
    """The closed form needs every event of the shape controllable."""
    return not any(u for _, _, _, edges in sig for _, u in edges)


def cell_shape(sig: Signature) -> CellShape:
    """The facts of every state of a shape (free states numbered after the kept ones)."""
    succ, in_c, term = _graph(sig)
    n = len(succ)
    pred: list[list[int]] = [[] for _ in range(n)]
    for u, sc in enumerate(succ):
        for v in sc:
            pred[v].append(u)
    end = _closure(succ, list(term), lambda x, v, f: f[v])
    outside_t = [t and not c for t, c in zip(term, in_c)]
    out = _closure(succ, outside_t, lambda x, v, f: f[v])
    avoid = _closure(succ, outside_t, lambda x, v, f: not in_c[x] and f[v])
    leave = _closure(succ, [False] * n, lambda x, v, f: (not in_c[v] and end[v]) or (in_c[v] and f[v]))
    ravoid = _closure(pred, [x == 0 and not in_c[0] for x in range(n)], lambda x, p, f: not in_c[x] and f[p])
    rleave = _closure(pred, [False] * n, lambda x, p, f: not in_c[p] or f[p])
    outside: dict[tuple[bool, int], int] = {}
    inside: dict[tuple[bool, bool, bool, bool], int] = {}
    trim = 0
    for x in range(n):
        if in_c[x]:
            key = (rleave[x], end[x], out[x], leave[x])
            inside[key] = inside.get(key, 0) + 1
        else:
            klass = _AVOIDS if avoid[x] else _PASSES if out[x] else _MUST_STOP if end[x] else _STUCK
            outside[ravoid[x], klass] = outside.get((ravoid[x], klass), 0) + 1
            trim += ravoid[x] and avoid[x]
    return CellShape(
        in_c[0], tuple(succ[0]), tuple(in_c), tuple(end), tuple(out), tuple(avoid), tuple(leave), outside, inside, trim
    )


def _graph(sig: Signature) -> tuple[list[list[int]], list[bool], list[bool]]:
    """Successors, in-c and pending flags of a shape's states, free states last
    (one per level, as :func:`.local._synthetic_window` numbers them)."""
    kept = len(sig)
    free: dict[int, int] = {}
    for _, _, _, edges in sig:
        for t, _ in edges:
            if t < 0 and t not in free:
                free[t] = kept + len(free)
    succ = [[t if t >= 0 else free[t] for t, _ in edges] for _, _, _, edges in sig] + [[] for _ in free]
    in_c = [at_c for at_c, _, _, _ in sig] + [False] * len(free)
    term = [pending or mark for _, pending, mark, _ in sig] + [True] * len(free)
    return succ, in_c, term


def _closure(
    links: Sequence[Sequence[int]], seed: list[bool], step: Callable[[int, int, list[bool]], bool]
) -> list[bool]:
    """The least fixpoint of f[x] = seed[x] or any(step(x, y, f) for y in links[x])
    (one pass per round; a topologically numbered shape settles in one or two)."""
    f = list(seed)
    n = len(f)
    points_back = any(y < x for x in range(n) for y in links[x])  # predecessor lists do
    order = range(n) if points_back else range(n - 1, -1, -1)
    changed = True
    while changed:
        changed = False
        for x in order:
            if not f[x] and any(step(x, y, f) for y in links[x]):
                f[x] = changed = True
    return f


def cell_outcome(shapes: Sequence[CellShape], obstacle: bool) -> tuple[int, tuple[frozenset[int], ...]]:
    """(|SUP_c(q)|, enabled root edge indices per robot) for robots of these
    shapes at q, every pair of them clashing in c (see the module docstring)."""
    if obstacle:
        return _obstacle_outcome(shapes)
    if sum(s.root_in_c for s in shapes) > 1:
        return 0, tuple(frozenset() for _ in shapes)
    enabled = tuple(
        frozenset(e for e, y in enumerate(s.root_edges) if _edge_ok(shapes, i, y)) for i, s in enumerate(shapes)
    )
    return _size(shapes), enabled


def _obstacle_outcome(shapes: Sequence[CellShape]) -> tuple[int, tuple[frozenset[int], ...]]:
    if any(s.root_in_c or not s.avoid[0] for s in shapes):
        return 0, tuple(frozenset() for _ in shapes)
    size = 1
    for s in shapes:
        size *= s.trim_outside
    return size, tuple(frozenset(e for e, y in enumerate(s.root_edges) if s.avoid[y]) for s in shapes)


def _edge_ok(shapes: Sequence[CellShape], i: int, y: int) -> bool:
    """Robot i's root edge into its state y keeps q completable."""
    at = [y if k == i else 0 for k in range(len(shapes))]
    if shapes[i].in_c[y]:
        if any(s.root_in_c for k, s in enumerate(shapes) if k != i):
            return False  # into a robot standing in c
        j = i
    else:
        j = next((k for k, s in enumerate(shapes) if k != i and s.root_in_c), -1)
    if j < 0:  # no robot in c
        return all(s.end[a] for s, a in zip(shapes, at)) and sum(not s.out[a] for s, a in zip(shapes, at)) <= 1
    rest = [k for k in range(len(shapes)) if k != j]
    return _completable(shapes[j], at[j], [shapes[k] for k in rest], [at[k] for k in rest])


def _completable(j: CellShape, x: int, others: Sequence[CellShape], at: Sequence[int]) -> bool:
    """Robot j in c at its state x, the others outside c at their states ``at``."""
    if j.out[x] and all(s.end[a] for s, a in zip(others, at)) and sum(not s.out[a] for s, a in zip(others, at)) <= 1:
        return True
    if j.end[x] and all(s.avoid[a] for s, a in zip(others, at)):
        return True
    return j.leave[x] and all(s.out[a] for s, a in zip(others, at))


def _size(shapes: Sequence[CellShape]) -> int:
    """States reachable from q and completable (see the module docstring)."""
    total = _count_outside(shapes, lambda ravoid, stuck, stop, avoid: not stuck and stop <= 1)
    for j, sj in enumerate(shapes):
        others = [s for k, s in enumerate(shapes) if k != j]
        no_other_root = not any(s.root_in_c for s in others)
        for (rleave, end, out, leave), mult in sj.inside.items():
            reach_any = not sj.root_in_c or (rleave and no_other_root)
            total += mult * _count_outside(others, _accept_with_one_in_c(reach_any, end, out, leave))
    return total


def _accept_with_one_in_c(reach_any: bool, end: bool, out: bool, leave: bool) -> Callable[..., bool]:
    """The test of :func:`_count_outside` for the others while robot j, with
    these facts at its state, is in c."""

    def accept(ravoid: bool, stuck: bool, stop: int, avoid: bool) -> bool:
        if not (reach_any or ravoid):
            return False
        return (out and not stuck and stop <= 1) or (end and avoid) or (leave and not stuck and stop == 0)

    return accept


def _count_outside(shapes: Sequence[CellShape], accept: Callable[..., bool]) -> int:
    """Tuples of states outside c, one per robot, whose summary passes
    ``accept(all ravoid, any stuck, robots that must stop in c (capped at 2),
    all avoid)``."""
    counts: dict[tuple[bool, bool, int, bool], int] = {(True, False, 0, True): 1}
    for s in shapes:
        nxt: dict[tuple[bool, bool, int, bool], int] = {}
        for (ra, stuck, stop, av), c in counts.items():
            for (ravoid, klass), m in s.outside.items():
                key = (
                    ra and ravoid,
                    stuck or klass == _STUCK,
                    min(2, stop + (klass <= _MUST_STOP)),
                    av and klass == _AVOIDS,
                )
                nxt[key] = nxt.get(key, 0) + c * m
        counts = nxt
    return sum(c for key, c in counts.items() if accept(*key))
