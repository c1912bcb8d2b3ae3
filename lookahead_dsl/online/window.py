"""One robot's N-step window, the paper's f^N(G_k, q_k), in a form built for speed.

A :class:`Window` holds the states of the truncation in local numbering
(local 0 is the robot's current state), the transitions that stay inside the
window, each state's cell and the flags the product needs: whether the state
is a true marker state, whether it can be reached by a string of length
exactly N (the paper's pending states), and whether it is a dead end of the
window.  Windows depend only on the robot automaton, the state and N, so a
:class:`WindowCache` computes each one once per robot model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Hashable, Iterable, Mapping, Sequence

from ..automata.automaton import Automaton


@dataclass(frozen=True)
class Window:
    """f^N(G_k, q_k) in local numbering; ``states[0]`` is q_k."""

    robot: int
    depth: int
    states: tuple[int, ...]
    succ: tuple[tuple[tuple[int, int], ...], ...]  # local: (label, local target)
    cells: tuple[int, ...]
    marked: tuple[bool, ...]
    exact: tuple[bool, ...]  # reachable from q_k by a string of length exactly N
    dead_end: tuple[bool, ...]  # no transition inside the window
    level: tuple[int, ...]  # breadth-first distance from q_k
    graded: bool  # every transition inside the window goes from level d to d + 1
    guarded: frozenset[int] | None = None  # cells where a mutex rule applies (None: not known)
    # what callers derive from the window alone, kept with it (the local
    # reading's shape ids by cell); not part of the window's value
    memo: dict[Hashable, int] = field(default_factory=dict, compare=False, repr=False)

    @property
    def size(self) -> int:
        return len(self.states)

    @cached_property
    def terminal(self) -> tuple[bool, ...]:
        """The window reading's per-robot pending flag: frontier, dead end or marker."""
        return tuple(e or d or m for e, d, m in zip(self.exact, self.dead_end, self.marked))


def window_of(
    robot: int,
    automaton: Automaton,
    cells: Mapping[int, int] | Sequence[int],
    state: int,
    n: int,
    guard: Callable[[int, Iterable[int]], frozenset[int]] | None = None,
) -> Window:
    """The N-step window of ``automaton`` at ``state`` (layered breadth-first search).

    ``cells`` maps automaton states to grid cells.  Layer i holds the states
    reachable by strings of length exactly i, so the exact-N flag is right
    even for automata whose paths to one state differ in length.
    ``guard(robot, cells)`` (optional) gives the window's ``guarded`` cells.
    """
    local: dict[int, int] = {state: 0}
    order = [state]
    layer = {state}
    exact_n: set[int] = {state} if n == 0 else set()
    for i in range(1, n + 1):
        nxt: set[int] = set()
        for s in sorted(layer):
            for label in sorted(automaton.delta[s]):
                t = automaton.delta[s][label]
                nxt.add(t)
                if t not in local:
                    local[t] = len(order)
                    order.append(t)
        layer = nxt
        if i == n:
            exact_n = nxt
    succ = []
    for s in order:
        d = automaton.delta[s]
        succ.append(tuple((lab, local[t]) for lab, t in sorted(d.items()) if t in local))
    marked = automaton.marked
    level, graded = _levels(succ)
    window_cells = tuple(cells[s] for s in order)
    return Window(
        robot=robot,
        depth=n,
        states=tuple(order),
        succ=tuple(succ),
        cells=window_cells,
        marked=tuple(s in marked for s in order),
        exact=tuple(s in exact_n for s in order),
        dead_end=tuple(not sc for sc in succ),
        level=level,
        graded=graded,
        guarded=guard(robot, window_cells) if guard is not None else None,
    )


def _levels(succ: Sequence[Sequence[tuple[int, int]]]) -> tuple[tuple[int, ...], bool]:
    """Breadth-first levels of the local states (numbered in discovery order),
    and whether every transition goes one level down."""
    level = [0] * len(succ)
    for i, sc in enumerate(succ):
        for _, j in sc:
            if j > i and level[j] == 0:
                level[j] = level[i] + 1
    graded = all(level[j] == level[i] + 1 for i, sc in enumerate(succ) for _, j in sc)
    return tuple(level), graded


class WindowCache:
    """Windows of one robot model, computed once per (state, N).

    ``guard(robot, cells)`` (optional) gives the cells where the robot can
    clash; the result is stored on each window as ``guarded``.
    """

    def __init__(
        self,
        robot: int,
        automaton: Automaton,
        cells: Mapping[int, int] | Sequence[int],
        guard: Callable[[int, Iterable[int]], frozenset[int]] | None = None,
    ) -> None:
        self.robot = robot
        self.automaton = automaton
        self.cells = cells
        self.guard = guard
        self._cache: dict[tuple[int, int], Window] = {}

    def get(self, state: int, n: int) -> Window:
        key = (state, n)
        w = self._cache.get(key)
        if w is None:
            w = self._cache[key] = window_of(self.robot, self.automaton, self.cells, state, n, self.guard)
        return w
