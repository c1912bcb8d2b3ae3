"""What the readers cost at their limits: wall time, CPU time and peak memory.

Each case runs the command once as a child process and reads the child's own
accounting (CPU seconds, peak resident memory); wall time is printed too but
depends on the machine's load (printed with the figures).  The cases are the
largest inputs the limits let through (they must check within 30 s and
1 GiB) and attacks the limits turn away (they must be refused small).
docs/language.md and docs/kernel.md quote these figures.

    python benchmarks/limits.py [--only NAME]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from child_usage import measured  # noqa: E402
from limit_specs import (  # noqa: E402
    ads,
    consts,
    crossing_robot,
    crossing_robots,
    crossing_tasks,
    doubling,
    one_move_robots,
)

SPEC = ROOT / "specs" / "paper_case_study.des"
TRACE = ROOT / "tests" / "cases" / "online" / "paper_smallest.trace.json"


def _write(where: Path, name: str, text: str) -> Path:
    path = where / name
    path.write_text(text, encoding="utf-8")
    return path


def _long_trace(steps: int) -> str:
    trace = json.loads(TRACE.read_text())
    real = trace["steps"][:-1]
    trace["steps"] = [
        {k: v for k, v in real[i % len(real)].items() if k != "group_supervisor_states"} for i in range(steps)
    ]
    return json.dumps(trace, separators=(",", ":"))


def cases(where: Path) -> dict[str, list]:
    """name -> command line (each input written into ``where``)."""
    w = where
    lists = "const A = " + " ".join(f"{k * 100_000 + 1}..{k * 100_000 + 99_999}" for k in range(10)) + "\n"
    lists += "const B = A\nwarehouse { grid 7 x 10 }\n"
    return {
        "grid 256x256, one crossing task": ["check", _write(w, "g.des", crossing_robot(256, 256))],
        "256x256, 7 robots crossing (899,640 cells)": ["check", _write(w, "r7.des", crossing_robots(256, 256, 7))],
        "the same, 30 mutex rules of 65,536 cells": [
            "check",
            _write(
                w, "mx.des", crossing_robots(256, 256, 7, "".join(f"mutex zone{k} cells 1..65536\n" for k in range(30)))
            ),
        ],
        "256x256, 8 robots crossing (refused)": ["check", _write(w, "r8.des", crossing_robots(256, 256, 8))],
        "256x256, 1 robot, 7 crossing tasks": ["check", _write(w, "t7.des", crossing_tasks(256, 256, 7))],
        "256x256, 1 robot, 8 crossing tasks (refused)": ["check", _write(w, "t8.des", crossing_tasks(256, 256, 8))],
        "MovingAI warehouse, 1,000 robots": ["check", _write(w, "fleet.des", _fleet())],
        "12,000 robots of one move (tokens)": ["check", _write(w, "tiny.des", one_move_robots(256, 256, 12_000))],
        "grid 128x128, slack 2 (965,050 cells)": [
            "check",
            _write(w, "s2.des", crossing_robot(128, 128, "lookahead 3 slack 2\n")),
        ],
        "grid 128x128, slack 2, 2 robots (refused)": [
            "check",
            _write(w, "s22.des", crossing_robots(128, 128, 2, "lookahead 3 slack 2\n")),
        ],
        "grid 256x256, slack 1 (refused)": [
            "check",
            _write(w, "s1.des", crossing_robot(256, 256, "lookahead 3 slack 1\n")),
        ],
        "grid 64x64, slack 4, one leg (E452)": [
            "check",
            _write(w, "s4.des", "warehouse { grid 64 x 64 }\nrobot 1 { start 1  goal 4096 }\nlookahead 3 slack 4\n"),
        ],
        "grid 1000x1000 (refused)": ["check", _write(w, "big.des", crossing_robot(1000, 1000))],
        "100,000 tokens (25,000 consts)": ["check", _write(w, "c.des", consts(25_000))],
        "200,000 consts (refused)": ["check", _write(w, "c2.des", consts(200_000))],
        "20,000 duplicate consts": ["check", _write(w, "d.des", consts(20_000, "X"))],
        "lists of 2,000,000 cells": ["check", _write(w, "l.des", lists)],
        "doubling constants x40 (refused)": ["check", _write(w, "x.des", doubling(40))],
        "a 16 MiB spec": ["check", _write(w, "m.des", "# " + "x" * (16 * 1024 * 1024 - 3) + "\n")],
        "include /dev/zero (refused)": ["check", _write(w, "z.des", 'include "/dev/zero"\n')],
        "tct sync of two 72 KB files (refused)": [
            "tct",
            "sync",
            w / "OUT.ADS",
            _write(w, "A.ADS", ads("A", 2000, [11, 13, 15], 1)),
            _write(w, "B.ADS", ads("B", 2000, [21, 23, 25], 2)),
        ],
        "tct info of a 16 MiB ADS": ["tct", "info", _write(w, "BIG.ADS", _big_ads())],
        "replay of 95,000 steps": [
            "render",
            SPEC,
            "--replay",
            _write(w, "t.json", _long_trace(95_000)),
            "-o",
            w / "r.html",
        ],
    }


def _fleet() -> str:
    """The spec of the 1,000 agents of the MovingAI warehouse (benchmarks/data)."""
    from lookahead_dsl.importers import movingai_model, movingai_spec, read_map, read_scenario

    data = ROOT / "benchmarks" / "data"
    grid = read_map(str(data / "warehouse-10-20-10-2-1.map"))
    return movingai_spec(movingai_model(grid, read_scenario(str(data / "warehouse-10-20-10-2-1-random-1.scen"), grid)))


def _big_ads() -> str:
    head = "BIG\nState size:\n1000000\nMarker states:\n0\nTransitions:\n"
    lines, size, s = [], len(head), 0
    while True:
        line = f"{s % 1_000_000} 11 {(s + 1) % 1_000_000}\n"
        if size + len(line) > 16 * 1024 * 1024:
            return head + "".join(lines)
        lines.append(line)
        size += len(line)
        s += 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="run the cases whose name holds this text")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (a shared machine: wall times vary)")
    print(f"{'case':46} {'exit':>4} {'wall s':>7} {'CPU s':>6} {'peak MB':>8}")
    with tempfile.TemporaryDirectory() as where:
        for name, argv in cases(Path(where)).items():
            if args.only and args.only not in name:
                continue
            start = time.perf_counter()
            child = measured([sys.executable, "-m", "lookahead_dsl", *map(str, argv)], timeout=1200)
            wall = time.perf_counter() - start
            print(
                f"{name:46} {child.returncode:>4} {wall:>7.1f} {child.cpu_seconds:>6.1f} {child.peak_kib / 1024:>8.0f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
