"""The paper's case study as a Model, for the warehouse tests.

``case_study()`` loads ``specs/paper_case_study.des``; ``hand_built()`` is
the same model written out from Fig. 6 as docs/design.md reads it, so a
test can check that the spec file says what the paper says.
"""

from dataclasses import replace
from functools import lru_cache
from pathlib import Path

from lookahead_dsl.semantics.model import Lookahead, Model, Rack, Robot, Task, Warehouse

SPEC = Path(__file__).resolve().parent.parent / "specs" / "paper_case_study.des"
STORAGE = (12, 13, 15, 16, 18, 19, 32, 33, 35, 36, 38, 39, 52, 53, 55, 56, 58, 59)
TASKS = {1: (7, 32, 70), 2: (4, 18, 64), 3: (1, 38, 67)}


@lru_cache(maxsize=1)
def _loaded() -> Model:
    from lookahead_dsl.semantics import load

    return load(str(SPEC))


def case_study(**lookahead) -> Model:
    """The three robots of §3.4 on the 7 x 10 grid, from the spec file, with
    ``lookahead`` settings (e.g. ``path="slack", slack=2``) replaced."""
    model = _loaded()
    return replace(model, lookahead=replace(model.lookahead, **lookahead)) if lookahead else model


def hand_built(**lookahead) -> Model:
    """The same case study built by hand, without the parser."""
    return Model(
        "paper_case_study.des",
        warehouse=Warehouse(7, 10, racks=tuple(Rack(c) for c in STORAGE)),
        robots=tuple(Robot(k, (Task(*t),)) for k, t in TASKS.items()),
        lookahead=Lookahead(**lookahead),
    )
