"""The paper's case study (Tatsuoka, Yang & Cai, §3.4): its numbers beside ours.

    python examples/paper_table.py [SPEC]

Builds the three robot models from ``specs/paper_case_study.des``, the plant,
the mutual-exclusion spec and the offline supervisor, and the 3-step
truncations the paper shows in Figs. 8 and 9.
"""

import sys
from pathlib import Path

import lookahead_dsl as la

ROOT = Path(__file__).resolve().parent.parent

PAPER = {
    "robot 1 states": 34,
    "robot 2 states": 25,
    "robot 3 states": 25,
    "plant states": 21_250,
    "offline supervisor states": 18_715,
    "window states at (7, 4, 1)": (7, 4, 7),
    "window states at (22, 27, 26)": (4, 8, 4),
}


def windows(robots, cells, n=3):
    """States of f^n(G_k, q_k) for each robot at the given cells."""
    return tuple(
        la.truncate(rm.automaton, rm.state_of(cell), n).automaton.num_states for rm, cell in zip(robots, cells)
    )


def ours(path):
    model = la.load(str(path))
    compiled = la.compile_warehouse(model)
    robots = compiled.robots
    row = {f"robot {rm.robot} states": rm.automaton.num_states for rm in robots}
    row["plant states"] = compiled.plant.num_states
    row["offline supervisor states"] = compiled.supervisor.num_states
    row["window states at (7, 4, 1)"] = windows(robots, (7, 4, 1))
    row["window states at (22, 27, 26)"] = windows(robots, (22, 27, 26))
    return row


def main():
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "specs" / "paper_case_study.des"
    got = ours(path)
    width = max(map(len, PAPER))
    print(f"{'':<{width}}  {'paper':>12}  {'ours':>12}")
    for key, paper in PAPER.items():
        mine = got[key]
        same = "same" if mine == paper else "DIFFERS"
        print(f"{key:<{width}}  {_show(paper):>12}  {_show(mine):>12}  {same}")
    return 0 if all(got[k] == v for k, v in PAPER.items()) else 1


def _show(value):
    return ", ".join(map(str, value)) if isinstance(value, tuple) else f"{value:,}"


if __name__ == "__main__":
    sys.exit(main())
