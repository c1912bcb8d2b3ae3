"""The knobs of the online supervisor, from the spec's ``lookahead`` line plus overrides."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from ..semantics.model import Lookahead
from ..semantics.settings import GUARDS
from .policy import POLICIES
from .product import ATTITUDES, READINGS

__all__ = ["GUARDS", "Settings"]


@dataclass(frozen=True)
class Settings:
    """How the online supervisor decides.

    - ``lookahead``, ``attitude``, ``reading``: DESIGN.md section 3.
    - ``choice``, ``seed``: the choice policy (see :mod:`.policy`).
    - ``decompose``: synthesize each independent group alone and let the
      other groups move when one group's SUP is empty (a less halting policy).
    - ``factor``: compute the monolithic ``window`` answer group by group
      (exact: the product of independent groups); False builds one product
      of all windows, for cross-checks.
    - ``grow``: variable lookahead; when gamma(q) is empty retry with
      N+1 .. ``grow`` (0: off).
    - ``guard``: the blocking answer.  ``filter`` never fires into a state
      that fails the banker's test; ``rescue`` also, when nothing passes,
      lets the first robot of a completion order take one step.
    - ``budget``: the largest product explored (states) before giving up.
    """

    lookahead: int = 3
    attitude: str = "optimistic"
    reading: str = "window"
    choice: str = "smallest"
    seed: int = 0
    decompose: bool = False
    factor: bool = True
    grow: int = 0
    guard: str = "off"
    budget: int = 2_000_000
    local_marking: str = "window"

    def __post_init__(self) -> None:
        if self.lookahead < 1:
            raise ValueError(f"lookahead must be at least 1, not {self.lookahead}")
        for name, value, allowed in (
            ("attitude", self.attitude, ATTITUDES),
            ("reading", self.reading, READINGS),
            ("choice", self.choice, POLICIES),
            ("guard", self.guard, GUARDS),
        ):
            if value not in allowed:
                raise ValueError(f"unknown {name} {value!r} (choose from {', '.join(allowed)})")

    @classmethod
    def of(cls, spec: Lookahead | None = None, **overrides) -> "Settings":
        """Settings from a spec's lookahead line; ``None`` overrides are ignored."""
        la = spec or Lookahead()
        base = cls(lookahead=la.n, attitude=la.attitude, reading=la.reading, choice=la.choice,
                   seed=la.seed, decompose=la.decompose, grow=la.grow, guard=la.guard)
        names = {f.name for f in fields(cls)}
        unknown = set(overrides) - names
        if unknown:
            raise TypeError(f"unknown setting(s): {', '.join(sorted(unknown))}")
        return replace(base, **{k: v for k, v in overrides.items() if v is not None})
