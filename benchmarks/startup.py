"""Start-up: ``lookahead check`` of the case study as a whole process.

Each run is a fresh interpreter (what a user waits for at the prompt); the
commands take turns, so a drift of the machine's speed hits them alike, and
the CPU time of each child comes from the operating system's accounting.
The yardsticks are the interpreter alone and the interpreter importing lark
and networkx (the libraries the language and the warehouse are built on),
so the ratios show what the package itself adds.

    python benchmarks/startup.py [--runs 15]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = "specs/paper_case_study.des"

COMMANDS = {
    "check": [sys.executable, "-m", "lookahead_dsl", "check", SPEC],
    "fmt --check": [sys.executable, "-m", "lookahead_dsl", "fmt", "--check", SPEC],
    "python alone": [sys.executable, "-c", "pass"],
    "import lark, networkx": [sys.executable, "-c", "import lark, networkx"],
}


def child_seconds(argv: list[str]) -> tuple[float, float]:
    """(wall, CPU) seconds of one run of ``argv``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        argv,
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        check=True,
        env={k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"},
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=15)
    args = ap.parse_args()
    for argv in COMMANDS.values():  # warm-up: byte code written, lark's tables cached
        child_seconds(argv)
    cpu: dict[str, list[float]] = {name: [] for name in COMMANDS}
    wall: dict[str, list[float]] = {name: [] for name in COMMANDS}
    for _ in range(args.runs):
        for name, argv in COMMANDS.items():
            w, c = child_seconds(argv)
            wall[name].append(w)
            cpu[name].append(c)
    print(f"median of {args.runs} runs each, taking turns (whole process)")
    for name in COMMANDS:
        print(
            f"  {name:24} cpu {statistics.median(cpu[name]) * 1000:7.1f} ms   "
            f"wall {statistics.median(wall[name]) * 1000:7.1f} ms"
        )
    check = statistics.median(cpu["check"])
    libs = statistics.median(cpu["import lark, networkx"])
    print(f"check / importing lark and networkx: {check / libs:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
