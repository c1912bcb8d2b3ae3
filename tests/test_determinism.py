"""The same spec gives byte-identical files, wherever and however it is run.

Every spec in specs/ goes through ``lookahead build`` (all four formats),
``fmt``, and for warehouse specs ``firmware``, ``render --grid`` (SVG, and
a robot as PDF and PNG) and, where the build has it, ``run --json --no-timing``;
the Small Factory's files go through ``tct`` sync, supcon, condat, dot and info.  Two runs differ in everything that must not matter:
the working folder, where the specs lie (a copy in the second run) and
PYTHONHASHSEED (0, then 1).  Each run is one process that drives the
commands through ``cli.main``, so the test stays quick.  Then every file is
compared byte for byte, and none may hold an absolute path, a time or a
version string.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from conftest import ROOT, require_tool

# Small enough that the 14-robot warehouse skips its plant, large enough that
# the case study (21,250) and the changes spec (28,900) build theirs.
BUDGET = "30000"

DRIVER = r"""
import contextlib, io, sys
from pathlib import Path
from lookahead_dsl.cli import main, parser

def call(*args, stdout=None, ok=(0,)):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main([str(a) for a in args])
    if stdout:
        Path(stdout).write_text(buf.getvalue(), encoding="utf-8")
    if status not in ok:
        sys.exit(f"lookahead {' '.join(map(str, args))} exited {status}")

commands = set(next(a for a in parser()._actions if hasattr(a, "choices") and a.choices).choices)

specs, budget = Path(sys.argv[1]), sys.argv[2]
for spec in sorted(specs.glob("*.des")):
    out = Path("out") / spec.stem
    call("build", spec, "-o", out / "build", "--format", "dot,ads,gen,json", "--budget", budget,
         stdout=out / "build.txt")
    call("fmt", spec, stdout=out / "fmt.des")
    if (out / "build" / "ROBOT1.ADS").exists():
        call("firmware", spec, "-o", out / "firmware", stdout=out / "firmware.txt")
        call("render", spec, "--grid", "-o", out / "grid.svg")
        call("render", spec, "ROBOT1", "-o", out / "robot1.pdf")
        call("render", spec, "ROBOT1", "-o", out / "robot1.png")
        if "run" in commands:  # blocked (exit 1) is an outcome like any other
            call("run", spec, "--json", "--no-timing", "--steps", "60", "--trace", out / "trace.json",
                 stdout=out / "run.json", ok=(0, 1))
    else:
        call("synth", spec, "--json", "--no-timing", stdout=out / "synth.json")

# TCT's procedures on the Small Factory's files.
ads, tct = Path("out/small_factory/build"), Path("out/small_factory/tct")
tct.mkdir()
call("tct", "sync", tct / "FACT.ADS", ads / "MACH1.ADS", ads / "MACH2.ADS", stdout=tct / "sync.txt")
call("tct", "supcon", tct / "SUP.ADS", tct / "FACT.ADS", ads / "SPEC.ADS", stdout=tct / "supcon.txt")
call("tct", "condat", tct / "SUP.TXT", tct / "FACT.ADS", tct / "SUP.ADS", stdout=tct / "condat.txt")
call("tct", "dot", tct / "SUP.dot", tct / "SUP.ADS", stdout=tct / "dot.txt")
call("tct", "info", tct / "SUP.ADS", "--json", stdout=tct / "info.json")
"""


def _start(cwd: Path, specs: Path, seed: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONHASHSEED=seed, PYTHONPATH=str(ROOT))
    return subprocess.Popen(
        [sys.executable, "-c", DRIVER, str(specs), BUDGET],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _files(run: subprocess.Popen, cwd: Path) -> dict[str, bytes]:
    _, err = run.communicate(timeout=240)
    assert run.returncode == 0, err[-3000:]
    assert "Traceback" not in err
    out = cwd / "out"
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """Both runs at once (they share nothing but the source tree)."""
    require_tool("dot")
    first, second = tmp_path_factory.mktemp("first"), tmp_path_factory.mktemp("second")
    shutil.copytree(ROOT / "specs", second / "specs")
    runs = _start(first, ROOT / "specs", "0"), _start(second, second / "specs", "1")
    return (first, _files(runs[0], first)), (second, _files(runs[1], second))


def test_every_spec_gives_the_same_files(two_runs):
    (_, a), (_, b) = two_runs
    specs = sorted(p.stem for p in (ROOT / "specs").glob("*.des"))
    assert sorted({name.split("/")[0] for name in a}) == specs
    assert sorted(a) == sorted(b), set(a) ^ set(b)
    differ = [name for name in a if a[name] != b[name]]
    assert not differ, f"files that differ between the runs: {differ}"
    # The runs did the work: plant and supervisor where the budget allows, a
    # picture per warehouse spec, a program per robot.
    assert "paper_case_study/build/SUPER.ADS" in a and "paper_case_study/build/PLANT.gen" in a
    assert "warehouse_15x20/build/ROBOT14.ADS" in a and "warehouse_15x20/build/PLANT.ADS" not in a
    assert a["paper_case_study/robot1.pdf"].startswith(b"%PDF")
    assert "warehouse_15x20/firmware/robot14/main.py" in a
    assert b"(12,24)" in a["small_factory/tct/supcon.txt"]  # Wonham's SUPER
    if "run" in _commands():
        assert b'"outcome"' in a["paper_case_study/run.json"] and "warehouse_15x20/trace.json" in a


def _commands() -> set[str]:
    from lookahead_dsl.cli import parser

    return set(next(a for a in parser()._actions if hasattr(a, "choices") and a.choices).choices)


def _version() -> str:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]


def test_no_path_time_or_version_in_any_file(two_runs):
    (first, a), (second, _) = two_runs
    paths = {str(ROOT), str(first), str(second), str(Path.home()), os.path.realpath(first)}
    stamps = [
        re.compile(rb"(?<![\d.])" + re.escape(_version().encode()) + rb"(?![\d.])"),  # our version
        re.compile(rb"(?i)\b(graphviz|cairo|python|lark|jinja2?|networkx) (version )?\d+\.\d+"),
        re.compile(rb"\b20\d\d-[01]\d-[0-3]\d\b"),  # a date
        re.compile(rb"\b[0-2]\d:[0-5]\d:[0-5]\d\b"),  # a time of day
        re.compile(rb"D:(?!19700101000000)\d{14}"),  # a PDF date
    ]
    for name, data in a.items():
        text_like = not name.endswith((".png", ".pdf"))
        for path in paths:
            assert path.encode() not in data, f"{name} holds the path {path}"
        for stamp in stamps:
            if text_like or stamp.pattern.startswith(rb"D:"):
                found = stamp.search(data)
                assert not found, f"{name} holds {found.group()!r}"


def test_pictures_lose_the_graphviz_version_and_the_pdf_date():
    import doctest

    from lookahead_dsl.export import render

    result = doctest.testmod(render)
    assert result.attempted >= 2 and result.failed == 0
