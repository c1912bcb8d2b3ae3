"""``lookahead firmware`` end to end, from real specs."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, check_golden, require_module, require_tool, run_cli

from lookahead_dsl import api
from lookahead_dsl.codegen import STUBS

GOLDEN = ROOT / "tests" / "cases" / "firmware" / "paper_case_study.ev3"
SPECS = sorted((ROOT / "specs").glob("*.des"))


def test_case_study_from_the_spec_matches_the_golden_programs(tmp_path):
    done = run_cli("firmware", "specs/paper_case_study.des", "-o", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines()[-1] == f"3 robot programs written to {tmp_path / 'out'}"
    assert "warning[W801]" in done.stderr  # no host block: 127.0.0.1
    for k in (1, 2, 3):
        written = (tmp_path / "out" / f"robot{k}" / "main.py").read_text(encoding="utf-8")
        assert written == (GOLDEN / f"robot{k}" / "main.py").read_text(encoding="utf-8")
        readme = (tmp_path / "out" / f"robot{k}" / "README.md").read_text(encoding="utf-8")
        assert readme.startswith(f"# Robot {k}\n") and "What to calibrate" in readme


def test_every_warehouse_spec_gives_programs_that_pass_the_gates(tmp_path):
    mpy_cross = require_tool("mpy-cross")
    require_module("mypy")
    checked = []
    for spec in SPECS:
        model = api.load(str(spec.relative_to(ROOT)))
        if model.warehouse is None or not model.robots:
            continue
        out = tmp_path / spec.stem
        for path in api.generate_firmware(model, out):
            if path.name != "main.py":
                continue
            done = subprocess.run(
                [mpy_cross, "-c", "1.11", "-mcache-lookup-bc", "-o", str(path.with_suffix(".mpy")), str(path)],
                capture_output=True,
                text=True,
            )
            assert done.returncode == 0, f"{path}: {done.stderr}"
            flat = tmp_path / "mypy" / f"{spec.stem}_{path.parent.name}.py"
            flat.parent.mkdir(exist_ok=True)
            shutil.copy(path, flat)
            checked.append(flat)
    assert len(checked) >= 4
    env = dict(os.environ, MYPYPATH=str(STUBS))
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--check-untyped-defs",
            "--cache-dir",
            str(tmp_path / "cache"),
            *map(str, checked),
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path / "mypy",
    )
    assert done.returncode == 0, done.stdout


@pytest.mark.parametrize(
    "args",
    [
        ("firmware", "specs/paper_case_study.des"),  # no -o
        ("firmware", "specs/paper_case_study.des", "-o", "x", "--port", "http"),
        ("firmware", "specs/paper_case_study.des", "-o", "x", "--port", "0"),
        ("firmware", "specs/paper_case_study.des", "-o", "x", "--transport", "carrier-pigeon"),
    ],
)
def test_bad_usage_exits_2_without_a_traceback(args, tmp_path):
    done = run_cli(*args, cwd=ROOT)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert not Path(ROOT / "x").exists()


CASES = ROOT / "tests" / "cases" / "firmware"
HOST_CASES = {  # golden stderr: what firmware says about the host address it is given
    "no_host_block": (["-o", "out"], 0),
    "bluetooth_ip_address": (["-o", "out", "--transport", "bluetooth", "--host", "192.168.1.5"], 2),
    "bluetooth_default_address": (["-o", "out", "--transport", "bluetooth"], 1),
    "tcp_bluetooth_address": (["-o", "out", "--host", "00:1A:7D:DA:71:13"], 2),
    "bluetooth_address": (["-o", "out", "--transport", "bluetooth", "--host", "00:1a:7d:da:71:13"], 0),
    "host_given": (["-o", "out", "--host", "192.168.1.5"], 0),
}


@pytest.mark.parametrize("case", sorted(HOST_CASES))
def test_host_address_messages(case, tmp_path, update_golden):
    args, code = HOST_CASES[case]
    done = run_cli("firmware", ROOT / "specs" / "paper_case_study.des", *args, cwd=tmp_path)
    assert done.returncode == code, done.stderr
    check_golden(CASES / f"{case}.err", done.stderr, update_golden)
    written = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("main.py"))
    assert written == ([f"out/robot{k}/main.py" for k in (1, 2, 3)] if code == 0 else [])
    if code == 0:  # the program connects where the command said
        program = (tmp_path / "out" / "robot1" / "main.py").read_text(encoding="utf-8")
        want = dict(zip(args[2::2], args[3::2])).get("--host", "127.0.0.1")
        assert f"HOST = {json.dumps(want)}" in program


def test_a_spec_without_robots_is_an_error_not_a_traceback(tmp_path):
    spec = tmp_path / "plain.des"
    spec.write_text(
        "automaton A {\n  events { 1 go }\n  states s\n  initial s\n  marked s\n  s -1-> s\n}\n", encoding="utf-8"
    )
    done = run_cli("firmware", spec, "-o", tmp_path / "out")
    assert done.returncode == 1 and "error[E801]" in done.stderr and "Traceback" not in done.stderr
