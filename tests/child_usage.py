"""Running a command as a child and reading its own peak memory and CPU time.

The child is started by a small go-between that reports the child's
accounting (``os.wait4``): Linux carries a parent's peak resident memory
into a child started from it, so a direct child of a large test process
would show the test process's peak.  Used by the reader attacks
(tests/test_reader_attacks.py) and benchmarks/limits.py.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_GO_BETWEEN = """
import os, subprocess, sys
child = subprocess.Popen(sys.argv[2:], stdin=subprocess.DEVNULL)
_, status, usage = os.wait4(child.pid, 0)
with open(sys.argv[1], "w") as f:
    f.write(f"{os.waitstatus_to_exitcode(status)} {usage.ru_maxrss} {usage.ru_utime + usage.ru_stime}")
"""


@dataclass
class Child:
    returncode: int
    stdout: str
    stderr: str
    peak_kib: int  # ru_maxrss, KiB on Linux
    cpu_seconds: float


class StillRunning(Exception):
    """The child ran past its timeout and was killed."""


def measured(argv: list[str], cwd: Path = ROOT, timeout: float = 600) -> Child:
    """Run ``argv``; its exit code, output, peak resident memory and CPU time."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    with tempfile.TemporaryDirectory() as where:
        report = Path(where) / "usage"
        with open(Path(where) / "out", "w+b") as out, open(Path(where) / "err", "w+b") as err:
            go = subprocess.Popen(
                [sys.executable, "-S", "-c", _GO_BETWEEN, str(report), *argv],
                cwd=cwd,
                stdout=out,
                stderr=err,
                stdin=subprocess.DEVNULL,
                env=env,
                start_new_session=True,
            )
            try:
                go.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(go.pid, signal.SIGKILL)
                go.wait()
                raise StillRunning(f"{argv} still ran after {timeout} s") from None
            out.seek(0)
            err.seek(0)
            stdout, stderr = out.read().decode(errors="replace"), err.read().decode(errors="replace")
        code, peak, cpu = report.read_text().split()
    return Child(int(code), stdout, stderr, int(peak), float(cpu))
