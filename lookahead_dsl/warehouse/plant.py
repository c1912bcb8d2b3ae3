"""Plant, mutual-exclusion spec and offline supervisor of a warehouse.

- The plant is the synchronous product of the robot automata (disjoint
  alphabets: every combination of robot states is reachable, the paper's
  34 x 25 x 25 = 21,250).
- The spec K is the plant minus the states that break a ``mutex`` rule (by
  default: no two robots in one grid cell; a zone holds at most its capacity;
  the waiting area and the delivery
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

from ..automata import PROGRESS_EVERY, Automaton, BudgetExceeded, supcon, sync
from ..automata import Progress as KernelProgress
from ..diagnostics import Diagnostic
from ..semantics.model import Model, Mutex
from .robots import RobotModel, robot_model
from .zones import Zones

DEFAULT_BUDGET = 2_000_000


@dataclass(frozen=True)
class Tick:
    """How far a stage of :func:`compile_warehouse` has come: ``done`` of
    ``total`` (None when unknown) ``unit``; ``phase`` is the kernel's step
    within the stage ("explore", "prune", "trim"; "" for the robots)."""

    stage: str  # "robots", "plant", "spec" or "supervisor"
    done: int
    total: int | None = None
    unit: str = "states"
    phase: str = ""


# progress(tick): every few thousand states of a long stage, and after each
# robot model.  finished(stage, compiled): as each stage ends ("robots",
# "plant", "spec", "supervisor"), with what is built so far.
Progress = Callable[[Tick], None]
Finished = Callable[[str, "Compiled"], None]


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
        sizes = ", ".join(
            f"{name} {'not built' if g is None else g.num_states}"
            for name, g in (("PLANT", self.plant), ("SPEC", self.spec), ("SUPER", self.supervisor))
        )
        return f"Compiled({robots}; {sizes} states)"

    def automata(self) -> dict[str, Automaton]:
        """Every built automaton by file name: ROBOT1.., PLANT, SPEC, SUPER."""
        out = {rm.automaton.name: rm.automaton for rm in self.robots}
        for name, g in (("PLANT", self.plant), ("SPEC", self.spec), ("SUPER", self.supervisor)):
            if g is not None:
                out[name] = g
        return out


def mutex_zones(model: Model) -> Zones:
    """The zones of the model's mutex rules (default: no two robots in one
    grid cell)."""
    w = model.warehouse
    grid = range(1, w.rows * w.cols + 1) if w is not None else range(0)
    return Zones(model.mutex or (Mutex(),), grid)


def plant_of(
    robots: Sequence[RobotModel], budget: int | None = DEFAULT_BUDGET, progress: KernelProgress | None = None
) -> Automaton:
    """The synchronous product of the robot automata (``BudgetExceeded``
    above ``budget``); ``state_labels`` are tuples of robot state labels."""
    return sync(*(rm.automaton for rm in robots), name="PLANT", budget=budget, progress=progress)


def plant_cells(plant: Automaton, robots: Sequence[RobotModel]) -> list[tuple[int, ...]]:
    """The robots' cells in every plant state (state order)."""
    maps = []
    for rm in robots:
        labels = rm.automaton.state_labels or range(rm.automaton.num_states)
        maps.append({label: rm.cells[s] for s, label in enumerate(labels)})
    # sync labels each product state with the tuple of its components' labels.
    labels = cast(tuple[tuple[Hashable, ...], ...], plant.state_labels or ())
    return [tuple(m[x] for m, x in zip(maps, t)) for t in labels]


def mutex_spec(
    model: Model, plant: Automaton, robots: Sequence[RobotModel], progress: Callable[[int], None] | None = None
) -> Automaton:
    """K: the plant without the states that break a mutex rule, trimmed to
    its reachable part, every state marked; ``progress(states)`` hears of
    the states found every few thousand."""
    respects = mutex_zones(model).judge([rm.robot for rm in robots])
    allowed = [respects(c) for c in plant_cells(plant, robots)]
    initial = plant.initial
    if plant.is_empty() or initial is None or not allowed[initial]:
        return Automaton.empty("SPEC", plant.events)
    index = {initial: 0}
    order = [initial]
    delta: list[dict[int, int]] = []
    for k, old in enumerate(order):  # grows while walked: breadth-first over allowed states
        if progress is not None and not k % PROGRESS_EVERY:
            progress(len(order))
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
    finished: Finished | None = None,
) -> Compiled:
    """Robot models, plant, mutex spec and offline supervisor of ``model``.

    What would exceed ``budget`` states is skipped (None) with a warning
    diagnostic ``W401``.  ``seconds`` holds the time of each stage;
    ``progress`` and ``finished`` (see :data:`Progress`) hear how far it is.
    """
    tick = progress or (lambda t: None)
    done = finished or (lambda stage, c: None)
    clock = time.perf_counter()
    models = list(robots) if robots is not None else _robot_models(model, tick)
    out = Compiled(models, None, None, None, seconds={"robots": time.perf_counter() - clock}, model=model)
    done("robots", out)
    bound = prod(rm.automaton.num_states for rm in models) if models else 0
    if not models:
        return out
    stage = _Stages(out, tick, done).run
    try:
        if bound > budget and _disjoint(models):
            raise BudgetExceeded(budget)
        plant = stage("plant", bound, lambda report: plant_of(models, budget, report))
        spec = stage(
            "spec", plant.num_states, lambda report: mutex_spec(model, plant, models, lambda n: report("explore", n))
        )
        # The meet of plant and spec has at most one state per spec state.
        stage(
            "supervisor",
            spec.num_states,
            lambda report: supcon(plant, spec, name="SUPER", budget=budget, progress=report),
        )
    except BudgetExceeded:
        out.diagnostics.append(_over_budget(bound, budget, out))
    return out


class _Stages:
    """Runs the stages of one compile: ticks at the start and as the kernel
    explores, the stage's time, its result in ``out``, ``finished`` at the end."""

    def __init__(self, out: Compiled, tick: Progress, done: Finished):
        self.out, self.tick, self.done = out, tick, done

    def run(self, name: str, total: int, work: Callable[[KernelProgress], Automaton]) -> Automaton:
        self.tick(Tick(name, 0, total))
        clock = time.perf_counter()
        result = work(lambda phase, states: self.tick(Tick(name, states, total, phase=phase)))
        self.out.seconds[name] = time.perf_counter() - clock
        setattr(self.out, name, result)
        self.done(name, self.out)
        return result


def _robot_models(model: Model, tick: Progress) -> list[RobotModel]:
    """Every robot's model, in robot order, with a tick before each."""
    robots = sorted(model.robots, key=lambda r: r.id)
    out: list[RobotModel] = []
    for r in robots:
        tick(Tick("robots", len(out), len(robots), unit=""))
        out.append(robot_model(model, r))
    return out


def _disjoint(models: Sequence[RobotModel]) -> bool:
    seen: set[int] = set()
    for rm in models:
        if seen & set(rm.automaton.events):
            return False
        seen |= set(rm.automaton.events)
    return True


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


def _plant_label(label: Hashable) -> Hashable:
    """A supervisor state's plant label: supcon labels are (plant, spec) pairs."""
    assert isinstance(label, tuple), "supcon labels its states with (plant, spec) pairs"
    return label[0]
