"""Plant, mutual-exclusion spec and offline supervisor of a warehouse.

- The plant is the synchronous product of the robot automata (disjoint
  alphabets: every combination of robot states is reachable, the paper's
  34 x 25 x 25 = 21,250).
- The spec K is the plant minus the states that break a ``mutex`` rule (by
  default: no two robots in one grid cell; the waiting area and the delivery
  hold any number), restricted to what stays reachable; every state of K is
  marked.
- The offline supervisor is TCT's ``supcon(plant, K)``, trim (18,715 states
  on the case study).

Above the state budget the plant (and with it spec and supervisor) is
skipped with a warning instead of running out of memory.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from math import prod
from typing import Callable, Hashable, Sequence, cast

from ..automata import Automaton, BudgetExceeded, supcon, sync
from ..diagnostics import Diagnostic
from ..semantics.model import Model, Mutex
from .robots import RobotModel, robot_models

DEFAULT_BUDGET = 2_000_000

# progress(stage, index, count): called as each stage starts ("plant",
# "spec", "supervisor"), and once more with index == count at the end.
Progress = Callable[[str, int, int], None]


@dataclass
class Compiled:
    """What :func:`compile_warehouse` builds; None where over the budget.
    ``model`` is the spec it was compiled from."""

    robots: list[RobotModel]
    plant: Automaton | None
    spec: Automaton | None
    supervisor: Automaton | None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)
    model: Model | None = field(default=None, compare=False)

    def __repr__(self) -> str:
        robots = ", ".join(f"{rm.automaton.name} {rm.automaton.num_states}" for rm in self.robots)
        sizes = ", ".join(f"{name} {'not built' if g is None else g.num_states}"
                          for name, g in (("PLANT", self.plant), ("SPEC", self.spec), ("SUPER", self.supervisor)))
        return f"Compiled({robots}; {sizes} states)"

    def automata(self) -> dict[str, Automaton]:
        """Every built automaton by file name: ROBOT1.., PLANT, SPEC, SUPER."""
        out = {rm.automaton.name: rm.automaton for rm in self.robots}
        for name, g in (("PLANT", self.plant), ("SPEC", self.spec), ("SUPER", self.supervisor)):
            if g is not None:
                out[name] = g
        return out


@dataclass(frozen=True)
class _Rule:
    """A mutex rule resolved against the robots: robot indices and cells."""

    robots: tuple[int, ...]
    cells: frozenset[int] | None  # None: every grid cell


def mutex_rules(model: Model, robots: Sequence[RobotModel]) -> list[_Rule]:
    """The model's mutex rules (default: all robots, every grid cell)."""
    rules = model.mutex or (Mutex(),)
    ids = [rm.robot for rm in robots]
    out = []
    for rule in rules:
        members = tuple(i for i, r in enumerate(ids) if rule.robots is None or r in rule.robots)
        out.append(_Rule(members, rule.cells))
    return out


def _cell_conflict(rules: Sequence[_Rule], grid_cells: frozenset[int]):
    """A function telling whether a tuple of robot cells breaks a rule."""

    def breaks(cells: Sequence[int]) -> bool:
        for rule in rules:
            scope = rule.cells if rule.cells is not None else grid_cells
            seen = set()
            for i in rule.robots:
                c = cells[i]
                if c in scope:
                    if c in seen:
                        return True
                    seen.add(c)
        return False

    return breaks


def plant_of(robots: Sequence[RobotModel], budget: int | None = DEFAULT_BUDGET) -> Automaton:
    """The synchronous product of the robot automata (``BudgetExceeded``
    above ``budget``); ``state_labels`` are tuples of robot state labels."""
    return sync(*(rm.automaton for rm in robots), name="PLANT", budget=budget)


def plant_cells(plant: Automaton, robots: Sequence[RobotModel]) -> list[tuple[int, ...]]:
    """The robots' cells in every plant state (state order)."""
    maps = []
    for rm in robots:
        labels = rm.automaton.state_labels or range(rm.automaton.num_states)
        maps.append({label: rm.cells[s] for s, label in enumerate(labels)})
    # sync labels each product state with the tuple of its components' labels.
    labels = cast(tuple[tuple[Hashable, ...], ...], plant.state_labels or ())
    return [tuple(m[x] for m, x in zip(maps, t)) for t in labels]


def mutex_spec(model: Model, plant: Automaton, robots: Sequence[RobotModel]) -> Automaton:
    """K: the plant without the states that break a mutex rule, trimmed to
    its reachable part, every state marked."""
    w = model.warehouse
    grid = frozenset(range(1, w.rows * w.cols + 1)) if w is not None else frozenset()
    breaks = _cell_conflict(mutex_rules(model, robots), grid)
    cells = plant_cells(plant, robots)
    allowed = [not breaks(c) for c in cells]
    initial = plant.initial
    if plant.is_empty() or initial is None or not allowed[initial]:
        return Automaton.empty("SPEC", plant.events)
    index = {initial: 0}
    order = [initial]
    delta: list[dict[int, int]] = []
    for old in order:  # grows while walked: breadth-first over allowed states
        row = {}
        for label, dst in plant.delta[old].items():
            if allowed[dst]:
                j = index.get(dst)
                if j is None:
                    j = index[dst] = len(order)
                    order.append(dst)
                row[label] = j
        delta.append(row)
    labels = [plant.label_of(s) for s in order]
    return Automaton("SPEC", plant.events, delta, 0, range(len(order)), labels)


def compile_warehouse(
    model: Model,
    budget: int = DEFAULT_BUDGET,
    *,
    robots: Sequence[RobotModel] | None = None,
    progress: Progress | None = None,
) -> Compiled:
    """Robot models, plant, mutex spec and offline supervisor of ``model``.

    What would exceed ``budget`` states is skipped (None) with a warning
    diagnostic ``W401``.  ``seconds`` holds the time of each stage.
    """
    report = progress or (lambda stage, i, n: None)
    clock = time.perf_counter()
    models = list(robots) if robots is not None else robot_models(model)
    out = Compiled(models, None, None, None, seconds={"robots": time.perf_counter() - clock}, model=model)
    bound = prod(rm.automaton.num_states for rm in models) if models else 0
    if not models:
        return out
    try:
        if bound > budget and _disjoint(models):
            raise BudgetExceeded(budget)
        report("plant", 0, 3)
        out.plant = _timed(out, "plant", lambda: plant_of(models, budget))
        report("spec", 1, 3)
        out.spec = _timed(out, "spec", lambda: mutex_spec(model, out.plant, models))
        report("supervisor", 2, 3)
        out.supervisor = _timed(
            out, "supervisor", lambda: supcon(out.plant, out.spec, name="SUPER", budget=budget)
        )
    except BudgetExceeded:
        out.diagnostics.append(_over_budget(bound, budget, out))
    report("done", 3, 3)
    return out


def _disjoint(models: Sequence[RobotModel]) -> bool:
    seen: set[int] = set()
    for rm in models:
        if seen & set(rm.automaton.events):
            return False
        seen |= set(rm.automaton.events)
    return True


def _timed(out: Compiled, stage: str, work):
    clock = time.perf_counter()
    result = work()
    out.seconds[stage] = time.perf_counter() - clock
    return result


def _over_budget(bound: int, budget: int, out: Compiled) -> Diagnostic:
    what = "plant" if out.plant is None else "supervisor"
    skipped = "plant, spec and supervisor" if out.plant is None else "supervisor"
    size = f" (the robots' product has {bound:,} states)" if out.plant is None else ""
    return Diagnostic(
        "W401",
        f"the {what} exceeds the state budget of {budget:,}{size}; skipped the {skipped}",
        None,
        "raise it with --budget N, or use the online supervisor (lookahead run)",
        severity="warning",
    )


def state_cells(compiled: Compiled) -> dict[str, list]:
    """For each built automaton (by file name), the cells of every state:
    a cell for a robot, a tuple of cells (robot order) for the others."""
    out: dict[str, list] = {rm.automaton.name: list(rm.cells) for rm in compiled.robots}
    if compiled.plant is None:
        return out
    cells = plant_cells(compiled.plant, compiled.robots)
    out["PLANT"] = cells
    by_label = dict(zip(compiled.plant.state_labels or (), cells))
    if compiled.spec is not None:
        out["SPEC"] = [by_label[x] for x in compiled.spec.state_labels or ()]
    if compiled.supervisor is not None:
        out["SUPER"] = [by_label[_plant_label(x)] for x in compiled.supervisor.state_labels or ()]
    return out


def _plant_label(label):
    """A supervisor state's plant label: supcon labels are (plant, spec) pairs."""
    return label[0]
