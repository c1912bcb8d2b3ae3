"""examples/late_robot.py runs as a user would run it and reports the late robot's run."""

from __future__ import annotations

import os
import re
import subprocess
import sys

from conftest import ROOT


def test_late_robot_example():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "late_robot.py"), "10"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 2
    for line in lines:
        # 53 events for the three robots of the case study plus robot 4's 15 moves
        assert re.search(
            r"robot 4 joins before event 11 at \(42, 0, 0, 0\); outcome delivered after 68 events", line
        ), line
