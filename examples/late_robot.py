"""A run of the online supervisor with a robot arriving late (the paper's Remark 2).

    python examples/late_robot.py [STEP]

Loads the case study, lets a fourth robot (start 10, item 35, goal 65) join
after STEP events (default 20), runs the online supervisor (N = 3,
optimistic, window, smallest label) and prints what happened.
"""

import sys
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from lookahead_dsl import api  # noqa: E402
from lookahead_dsl.semantics.model import Change, Robot, Task  # noqa: E402


def main(step: int) -> int:
    model = api.load(str(ROOT / "specs" / "paper_case_study.des"))
    robot4 = Robot(4, (Task(10, 35, 65),))
    model = replace(model, changes=(Change(step=step, kind="arrive", robot=robot4, robot_id=4),))
    for guard in ("off", "rescue"):
        run = api.run(model, guard=guard)
        joined = next(i for i, s in enumerate(run.steps) if s.changes)
        print(f"guard {guard}: robot 4 joins before event {joined + 1} at "
              f"{run.steps[joined].state}; outcome {run.outcome} after {run.events_fired} events, "
              f"largest SUP(q) {run.max_supervisor_states}")
        if run.reason:
            print(f"  why: {run.reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 20))
