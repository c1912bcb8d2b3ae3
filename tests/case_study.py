"""The paper's case study as a Model, for the warehouse tests.

Built by hand (Fig. 6 as DESIGN.md §2 reconstructs it); once the language
loads ``specs/paper_case_study.des`` the tests also check that the file gives
the same model.
"""

from lookahead_dsl.semantics.model import Lookahead, Model, Rack, Robot, Task, Warehouse

STORAGE = (12, 13, 15, 16, 18, 19, 32, 33, 35, 36, 38, 39, 52, 53, 55, 56, 58, 59)
TASKS = {1: (7, 32, 70), 2: (4, 18, 64), 3: (1, 38, 67)}


def case_study(**lookahead) -> Model:
    """The three robots of §3.4 on the 7 x 10 grid."""
    return Model(
        "paper_case_study.des",
        warehouse=Warehouse(7, 10, racks=tuple(Rack(c) for c in STORAGE)),
        robots=tuple(Robot(k, (Task(*t),)) for k, t in TASKS.items()),
        lookahead=Lookahead(**lookahead),
    )
