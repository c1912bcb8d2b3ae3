"""A run of the online supervisor with a robot arriving late (the paper's Remark 2).

    python examples/late_robot.py [STEP]

Loads the case study, lets a fourth robot (start 10, item 35, goal 65) join
after STEP events (default 20), runs the online supervisor (N = 3,
optimistic, window, smallest label) and prints what happened.
"""

import sys
from pathlib import Path

import lookahead_dsl as la

SPEC = Path(__file__).resolve().parent.parent / "specs" / "paper_case_study.des"


def main(step: int) -> int:
    # the case study with one more line of the language: robot 4 arrives after `step` events
    late = f"\nat step {step} robot 4 {{ start 10  item 35  goal 65 }}\n"
    model = la.load_text(SPEC.read_text(encoding="utf-8") + late, str(SPEC))
    for guard in ("off", "rescue"):
        run = la.run(model, guard=guard)
        joined = next(i for i, s in enumerate(run.steps) if s.changes)
        print(
            f"guard {guard}: robot 4 joins before event {joined + 1} at "
            f"{run.steps[joined].state}; outcome {run.outcome} after {run.events_fired} events, "
            f"largest SUP(q) {run.max_supervisor_states}"
        )
        if run.reason:
            print(f"  why: {run.reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 20))
