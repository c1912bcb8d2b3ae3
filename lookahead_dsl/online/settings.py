"""The knobs of the online supervisor: the spec's ``lookahead`` line plus two of its own.

:class:`Settings` *is* a :class:`~lookahead_dsl.semantics.model.Lookahead`
(``n``, ``attitude``, ``reading``, ``choice``, ``seed``, ``decompose``,
``grow``, ``guard``, ``admit``, with the types and values of
:mod:`lookahead_dsl.semantics.options`) with ``factor`` and ``budget`` added.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

from ..semantics.model import Lookahead
from ..semantics.options import ATTITUDES, CHOICES, GUARDS, READINGS, require
from .trace import Scalar

__all__ = ["Settings"]


@dataclass(frozen=True)
class Settings(Lookahead):
    """How the online supervisor decides.

    - ``n``, ``attitude``, ``reading``: the lookahead line (docs/online.md).
    - ``choice``, ``seed``: the choice policy (see :mod:`.policy`).
    - ``decompose``: synthesize each independent group alone and let the
      other groups move when one group's SUP is empty (a less halting policy).
    - ``grow``: variable lookahead; when gamma(q) is empty retry with
      N+1 .. ``grow`` (0: off).
    - ``guard``: the blocking answer.  ``filter`` never fires into a state
      that fails the banker's test; ``rescue`` also, when nothing passes,
      lets the first robot of a completion order take one step.
    - ``admit``: at most this many robots on the grid at once (None: no
      limit); a robot in the waiting area enters only while fewer hold a
      grid cell (:mod:`.admit`).
    - ``factor``: compute the monolithic ``window`` answer group by group
      (exact: the product of independent groups); False builds one product
      of all windows, for cross-checks.
    - ``budget``: the largest window product explored (states) before
      giving up with :class:`~lookahead_dsl.automata.BudgetExceeded`.
    """

    factor: bool = True
    budget: int = 2_000_000

    def __post_init__(self) -> None:
        if self.n < 1:
            raise ValueError(f"lookahead must be at least 1, not {self.n}")
        require(self.attitude, ATTITUDES, "attitude")
        require(self.reading, READINGS, "reading")
        require(self.choice, CHOICES, "choice")
        require(self.guard, GUARDS, "guard")

    @classmethod
    def of(cls, spec: Lookahead | None = None, **overrides: Any) -> Settings:
        """Settings from a spec's lookahead line; ``None`` overrides are ignored."""
        line = spec or Lookahead()
        names = {f.name for f in fields(cls)}
        unknown = set(overrides) - names
        if unknown:
            raise TypeError(f"unknown setting(s): {', '.join(sorted(unknown))}")
        base = cls(**{f.name: getattr(line, f.name) for f in fields(Lookahead)})
        return replace(base, **{k: v for k, v in overrides.items() if v is not None})

    def summary(self) -> dict[str, Scalar]:
        """The settings a run reports (its JSON ``settings``)."""
        return {
            "lookahead": self.n,
            "attitude": self.attitude,
            "reading": self.reading,
            "choice": self.choice,
            "seed": self.seed,
            "decompose": self.decompose,
            "grow": self.grow,
            "guard": self.guard,
            "admit": self.admit,
        }
