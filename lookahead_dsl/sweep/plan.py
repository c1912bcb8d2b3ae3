"""What a sweep runs: its arguments, its sources (specs and instances) and its runs.

A sweep is the product of its axes (:data:`AXES`, one list each, ``None``
for the spec's own setting), over every source and robot count, times the
seeds of the choice policy.  :func:`runs` lists the runs in the order of
``results.csv``: sources, then robots, then the axes in column order, then
seeds.  Each run carries everything its result depends on (the model is
sent once per source), so it gives the same result wherever it runs.
"""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass, fields, replace
from functools import cached_property
from itertools import product
from typing import Any, Iterator, Sequence

from ..semantics.model import Lookahead, Model
from ..semantics.options import ATTITUDES, CHOICES, GUARDS, READINGS

__all__ = [
    "AXES",
    "COLUMNS",
    "KEY",
    "TIMING",
    "Job",
    "Source",
    "SweepArgs",
    "differences",
    "keep_robots",
    "runs",
    "with_slack",
]

# The swept settings, in column order, with the Settings field each one sets.
AXES = ("lookahead", "attitude", "reading", "choice", "guard", "grow", "decompose")
FIELD = {"lookahead": "n"}
KEY = ("spec", "robots", *AXES, "seed")
TIMING = ("decision_ms_p50", "decision_ms_p99", "decision_ms_max", "seconds")
COLUMNS = (
    KEY
    + ("outcome", "events", "makespan", "makespan_lower_bound", "sum_of_costs", "max_sup_states", "rescue_moves")
    + TIMING
)
# The values a word axis may take (semantics/options.py is their one home).
WORDS: dict[str, tuple[str, ...]] = {"attitude": ATTITUDES, "reading": READINGS, "choice": CHOICES, "guard": GUARDS}


@dataclass(frozen=True)
class SweepArgs:
    """Everything a sweep's results depend on (not where it runs).

    ``None`` for an axis: the spec's own setting; ``seeds`` None: the spec's
    seed; ``robots`` None: every robot of a spec (required with
    ``instances``); ``slack`` None: the spec's path policy, else one variant
    per value (0: shortest paths).
    """

    specs: tuple[str, ...] = ()
    instances: int = 0
    grid: tuple[int, int] = (6, 8)
    robots: tuple[int, ...] | None = None
    lookahead: tuple[int, ...] | None = None
    attitude: tuple[str, ...] | None = None
    reading: tuple[str, ...] | None = None
    choice: tuple[str, ...] | None = None
    guard: tuple[str, ...] | None = None
    grow: tuple[int, ...] | None = None
    decompose: tuple[bool, ...] | None = None
    seeds: int | None = None
    slack: tuple[int, ...] | None = None
    budget: int | None = None
    models: tuple[str, ...] = ()  # a digest of each source's model, in source order

    def to_json(self) -> dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> SweepArgs:
        known = {f.name for f in fields(cls)}
        if not isinstance(data, dict) or set(data) != known:
            raise ValueError("not the arguments of a sweep")
        values: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}
        return cls(**values)


def differences(old: SweepArgs, new: SweepArgs) -> list[str]:
    """What differs, one phrase per argument (``--lookahead: 2,3,4 before, 3 now``)."""
    out = []
    for f in fields(SweepArgs):
        a, b = getattr(old, f.name), getattr(new, f.name)
        if a == b:
            continue
        if f.name == "models":
            out.append("the specs' contents (a spec or an include changed)")
        else:
            out.append(f"{'SPEC' if f.name == 'specs' else '--' + f.name}: {_shown(a)} before, {_shown(b)} now")
    return out


def _shown(value: Any) -> str:
    if value is None:
        return "(not given)"
    if isinstance(value, tuple):
        return ",".join(_word(v) for v in value) or "(none)"
    return _word(value)


def _word(value: Any) -> str:
    return ("on" if value else "off") if isinstance(value, bool) else str(value)


@dataclass(frozen=True)
class Source:
    """One model a sweep runs: its ``spec`` column, its family (instances of
    one generator share one) and its robot count."""

    spec: str
    family: str
    model: Model

    @property
    def robots(self) -> int:
        return len(self.model.robots)

    @cached_property
    def digest(self) -> str:
        """Names the model's content (not its file's path)."""
        return hashlib.sha256(repr(replace(self.model, file="")).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Job:
    """One run: which source (its index), its row's key and its settings."""

    index: int  # position in results.csv
    source: int
    key: tuple[str, ...]  # the KEY columns, as written
    settings: tuple[tuple[str, Any], ...]  # Settings fields
    outside: tuple[int, ...]  # the waiting area and the delivery

    @property
    def name(self) -> str:
        return f"run-{self.index}-" + hashlib.sha256("\x1f".join(self.key).encode()).hexdigest()[:12]


def keep_robots(model: Model, n: int) -> Model:
    """The model with its first ``n`` robots (``ValueError`` when it has fewer);
    changes about the robots left out go too."""
    if n > len(model.robots):
        raise ValueError(f"{model.file} has {len(model.robots)} robots, fewer than --robots {n}")
    kept = model.robots[:n]
    ids = {r.id for r in kept}
    changes = tuple(
        c for c in model.changes if c.kind == "block" or (c.robot.id if c.robot is not None else c.robot_id) in ids
    )
    return replace(model, robots=kept, changes=changes)


def with_slack(model: Model, slack: int) -> Model:
    """The model with shortest paths (0) or paths up to ``slack`` moves longer."""
    line = model.lookahead
    return replace(model, lookahead=replace(line, path="slack" if slack else "shortest", slack=slack))


def runs(args: SweepArgs, sources: Sequence[Source]) -> Iterator[Job]:
    """Every run of the sweep, in results.csv order."""
    index = 0
    for k, src in enumerate(sources):
        line = src.model.lookahead
        w = src.model.warehouse
        outside = (w.waiting, w.delivery_cell) if w is not None else (0,)
        axes = [getattr(args, a) or (_own(line, a),) for a in AXES]
        seeds = range(args.seeds) if args.seeds is not None else (line.seed,)
        for values in product(*axes):
            for seed in seeds:
                key = (src.spec, str(src.robots), *(_word(v) for v in values), str(seed))
                settings = tuple((FIELD.get(a, a), v) for a, v in zip(AXES, values)) + (("seed", seed),)
                if args.budget is not None:
                    settings += (("budget", args.budget),)
                yield Job(index, k, key, settings, outside)
                index += 1


def _own(line: Lookahead, axis: str) -> Any:
    return getattr(line, FIELD.get(axis, axis))
