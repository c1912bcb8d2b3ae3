"""Validation gates for every generated EV3 program (docs/firmware.md), and the
case study's golden programs."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import jinja2
import pytest
from conftest import ROOT, check_golden, require_module, require_tool

from lookahead_dsl.codegen import STUBS, generate_firmware, render_robot
from lookahead_dsl.codegen.firmware import _environment, connection
from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.semantics.model import Calibration
from tests.firmware_support import case_study_model

SHEBANG = "#!/usr/bin/env pybricks-micropython\n"
GOLDEN = ROOT / "tests" / "cases" / "firmware" / "paper_case_study.ev3"


def variants() -> dict[str, str]:
    """name -> program text, for every kind of program the generator makes."""
    model = case_study_model()
    tcp = connection(model)
    out = {f"tcp_robot{r.id}": render_robot(model, r, tcp)["main.py"] for r in model.robots}
    bt = connection(model, transport="bluetooth", host="00:17:E9:00:00:01")
    out["bluetooth_robot1"] = render_robot(model, model.robots[0], bt)["main.py"]
    blue = case_study_model(calibration=Calibration(line_color="blue", kp=0.8))
    out["blue_lines_robot2"] = render_robot(blue, blue.robots[1], tcp)["main.py"]
    return out


@pytest.fixture(scope="module")
def programs(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("programs")
    paths = {}
    for name, text in variants().items():
        path = folder / f"{name}.py"
        path.write_text(text, encoding="utf-8")
        paths[name] = path
    return paths


def test_every_program_starts_with_the_exact_shebang(programs):
    for name, path in programs.items():
        assert path.read_text(encoding="utf-8").startswith(SHEBANG), name


def test_every_program_compiles_with_mpy_cross_for_micropython_1_11(programs, tmp_path):
    mpy_cross = require_tool("mpy-cross")
    for name, path in programs.items():
        done = subprocess.run(
            [mpy_cross, "-c", "1.11", "-mcache-lookup-bc", "-o", str(tmp_path / f"{name}.mpy"), str(path)],
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, f"{name}: {done.stderr}"


def test_mpy_cross_rejects_newer_syntax(tmp_path):
    """The gate has teeth: what MicroPython 1.11 cannot parse fails it."""
    mpy_cross = require_tool("mpy-cross")
    for i, line in enumerate(['x = 1\nprint(f"{x}")\n', "x: int = 1\n", "if (y := 2):\n    pass\n"]):
        path = tmp_path / f"new{i}.py"
        path.write_text(line, encoding="utf-8")
        done = subprocess.run([mpy_cross, "-c", "1.11", "-mcache-lookup-bc", str(path)], capture_output=True, text=True)
        assert done.returncode != 0, line


def _mypy(paths: list[Path], cache: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, MYPYPATH=str(STUBS))
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--check-untyped-defs",
            "--no-error-summary",
            "--cache-dir",
            str(cache),
            *map(str, paths),
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=paths[0].parent,
    )


def test_every_program_passes_mypy_against_the_pybricks_2_0_stubs(programs, tmp_path):
    require_module("mypy")
    pybricks = require_module("pybricks")
    assert (Path(list(pybricks.__path__)[0]) / "robotics.pyi").exists()
    done = _mypy(list(programs.values()), tmp_path / "cache")
    assert done.returncode == 0, done.stdout + done.stderr


def test_mypy_catches_a_call_that_crashes_on_v2(programs, tmp_path):
    """DriveBase.drive takes ints on v2: a float speed must fail the gate."""
    require_module("mypy")
    text = programs["tcp_robot1"].read_text(encoding="utf-8")
    bad = tmp_path / "bad.py"
    bad.write_text(text.replace("self.base.drive(DRIVE_SPEED,", "self.base.drive(DRIVE_SPEED * 1.5,"), encoding="utf-8")
    done = _mypy([bad], tmp_path / "cache")
    assert done.returncode != 0 and '"drive" of "DriveBase"' in done.stdout, done.stdout


def test_only_mailbox_lines_carry_type_ignore(programs):
    for name, path in programs.items():
        for line in path.read_text(encoding="utf-8").splitlines():
            if "type: ignore" in line:
                assert "Mailbox" in line, f"{name}: {line}"


def test_no_fstrings_annotations_or_walrus_in_programs(programs):
    for name, path in programs.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            assert not isinstance(node, (ast.JoinedStr, ast.AnnAssign, ast.NamedExpr)), (name, node.lineno)
            if isinstance(node, ast.FunctionDef):
                assert node.returns is None, (name, node.lineno)
                assert all(a.annotation is None for a in node.args.args), (name, node.lineno)


def test_header_names_the_spec_and_has_no_time_or_version(programs):
    text = programs["tcp_robot1"].read_text(encoding="utf-8")
    head = text.splitlines()[1:3]
    assert head == [
        "# Generated by `lookahead firmware` from specs/paper_case_study.des.",
        "# Do not edit: change the spec and generate again.",
    ]
    assert not re.search(r"\d{4}-\d\d-\d\d|\d\d:\d\d|0\.1\.0|version", text, re.I)


def test_absolute_spec_paths_do_not_reach_the_program():
    model = case_study_model(file="/home/someone/specs/paper_case_study.des")
    text = render_robot(model, model.robots[0], connection(model))["main.py"]
    assert "/home/someone" not in text and "from paper_case_study.des." in text


@pytest.mark.parametrize("robot", [1, 2, 3])
def test_case_study_programs_match_their_golden_files(robot, update_golden, tmp_path):
    model = case_study_model()
    written = generate_firmware(model, tmp_path)
    assert [p.relative_to(tmp_path).as_posix() for p in written] == [
        f"robot{k}/{name}" for k in (1, 2, 3) for name in ("README.md", "main.py")
    ]
    check_golden(
        GOLDEN / f"robot{robot}" / "main.py",
        (tmp_path / f"robot{robot}" / "main.py").read_text(encoding="utf-8"),
        update_golden,
    )


def test_golden_programs_pass_the_gates_and_carry_their_robot(tmp_path):
    """The accepted goldens themselves compile and are robot k's program."""
    mpy_cross = require_tool("mpy-cross")
    for k, (start, item, goal) in {1: (7, 32, 70), 2: (4, 18, 64), 3: (1, 38, 67)}.items():
        path = GOLDEN / f"robot{k}" / "main.py"
        text = path.read_text(encoding="utf-8")
        assert text.startswith(SHEBANG)
        assert f"\nROBOT = {k}\n" in text
        assert f'\nERRANDS = (({item}, "pickup"), (71, "drop"))\n' in text
        assert f"# Robot {k}: start {start}, item {item}, goal {goal}." in text
        done = subprocess.run(
            [mpy_cross, "-c", "1.11", "-mcache-lookup-bc", "-o", str(tmp_path / f"g{k}.mpy"), str(path)],
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stderr


def test_generation_is_deterministic(tmp_path):
    model = case_study_model()
    a = [p.read_bytes() for p in generate_firmware(model, tmp_path / "a")]
    b = [p.read_bytes() for p in generate_firmware(model, tmp_path / "b")]
    assert a == b


def test_options_override_the_spec_host_settings():
    model = case_study_model(token="s3cret")
    conn = connection(model, host="10.0.0.5", port=6000, token="other")
    text = render_robot(model, model.robots[0], conn)["main.py"]
    assert 'HOST = "10.0.0.5"' in text and "PORT = 6000" in text and 'TOKEN = "other"' in text
    text = render_robot(model, model.robots[0], connection(model))["main.py"]
    assert 'HOST = "127.0.0.1"' in text and "PORT = 5050" in text and 'TOKEN = "s3cret"' in text


def test_strings_with_quotes_stay_python_literals():
    model = case_study_model(token="a\"b\\c'd\u00e9")
    text = render_robot(model, model.robots[0], connection(model))["main.py"]
    line = next(l for l in text.splitlines() if l.startswith("TOKEN = "))
    assert ast.literal_eval(line.split(" = ", 1)[1]) == "a\"b\\c'd\u00e9"


def test_templates_use_strict_undefined():
    env = _environment()
    with pytest.raises(jinja2.UndefinedError):
        env.get_template("main.py.j2").render({"robot": 1})


@pytest.mark.parametrize(
    "change, code",
    [
        (dict(transport="carrier-pigeon"), "E802"),
        (dict(port=70000), "E803"),
    ],
)
def test_bad_options_are_diagnostics(change, code, tmp_path):
    with pytest.raises(DiagnosticError) as err:
        generate_firmware(case_study_model(), tmp_path, **change)
    assert [d.code for d in err.value.diagnostics] == [code]


@pytest.mark.parametrize(
    "calibration, code",
    [
        (Calibration(left_motor="E"), "E804"),
        (Calibration(left_sensor="S9"), "E804"),
        (Calibration(line_color="red"), "E804"),
        (Calibration(wheel_diameter=0), "E805"),
        (Calibration(left_motor="C", right_motor="C"), "E806"),
    ],
)
def test_bad_calibration_is_a_diagnostic(calibration, code, tmp_path):
    with pytest.raises(DiagnosticError) as err:
        generate_firmware(case_study_model(calibration=calibration), tmp_path)
    assert code in [d.code for d in err.value.diagnostics]


def test_no_warehouse_is_a_diagnostic(tmp_path):
    model = replace(case_study_model(), warehouse=None)
    with pytest.raises(DiagnosticError) as err:
        generate_firmware(model, tmp_path)
    assert [d.code for d in err.value.diagnostics] == ["E801"]


def test_tasks_that_arrive_later_get_programs_and_errands(tmp_path):
    """Robot 1 gets a second task at step 30; robot 4 arrives at step 20."""
    from lookahead_dsl.codegen.firmware import errands, fleet
    from lookahead_dsl.semantics.model import Change, Robot, Task

    base = case_study_model()
    later = (
        Change(step=30, kind="arrive", robot=Robot(id=1, tasks=(Task(70, 59, 68),))),
        Change(step=20, kind="arrive", robot=Robot(id=4, tasks=(Task(10, 35, 65),), token="k4")),
        Change(step=45, kind="fail", robot_id=3),
    )
    model = replace(base, changes=later)
    robots = fleet(model)
    assert [r.id for r in robots] == [1, 2, 3, 4]
    assert robots[0].tasks == (Task(7, 32, 70), Task(70, 59, 68))
    assert errands(robots[0], 71) == ((32, "pickup"), (70, "drop"), (59, "pickup"), (71, "drop"))
    written = generate_firmware(model, tmp_path)
    assert (tmp_path / "robot4" / "main.py") in written
    text = (tmp_path / "robot4" / "main.py").read_text(encoding="utf-8")
    assert 'TOKEN = "k4"' in text and "# Robot 4: start 10, item 35, goal 65." in text


def test_no_task_and_unknown_sides_are_diagnostics(tmp_path):
    from lookahead_dsl.semantics.model import Layout, Robot

    model = replace(case_study_model(), robots=(Robot(id=1, tasks=()),))
    with pytest.raises(DiagnosticError) as err:
        generate_firmware(model, tmp_path)
    assert [d.code for d in err.value.diagnostics] == ["E807"]
    model = replace(case_study_model(), layout=Layout(parking_side="up"))
    with pytest.raises(DiagnosticError) as err:
        generate_firmware(model, tmp_path)
    assert [d.code for d in err.value.diagnostics] == ["E808"]


def test_the_host_address_must_suit_the_transport(tmp_path):
    model = case_study_model()
    warnings: list = []
    generate_firmware(model, tmp_path / "a", warnings=warnings)  # no host block: 127.0.0.1
    assert [d.code for d in warnings] == ["W801"]
    for host in ("192.168.0.10", "robots-host.local"):
        warnings = []
        generate_firmware(model, tmp_path / "b", host=host, warnings=warnings)
        assert warnings == []
    for host in ("localhost", "::1", "127.0.1.1"):
        warnings = []
        generate_firmware(model, tmp_path / "c", host=host, warnings=warnings)
        assert [d.code for d in warnings] == ["W801"], host
    for host in ("192.168.1.5", "00:1A:7D:DA:71", "00:1A:7D:DA:71:1G", "001A7DDA7113"):
        with pytest.raises(DiagnosticError) as err:
            generate_firmware(model, tmp_path / "d", transport="bluetooth", host=host)
        assert [d.code for d in err.value.diagnostics] == ["E809"], host
    warnings = []
    generate_firmware(model, tmp_path / "e", transport="bluetooth", host="00:1a:7D:DA:71:13", warnings=warnings)
    assert warnings == []


def test_every_firmware_code_is_catalogued_and_tested():
    from lookahead_dsl.diagnostics.codes import FIRMWARE as CODES

    source = (ROOT / "lookahead_dsl" / "codegen" / "firmware.py").read_text(encoding="utf-8")
    used = set(re.findall(r'Diagnostic\(\s*"([EW]8\d\d)"', source))
    assert used == set(CODES)
    tests = "".join(p.read_text(encoding="utf-8") for p in (ROOT / "tests").glob("test_firmware_*.py"))
    assert {c for c in CODES if f'"{c}"' in tests or f"[{c}]" in tests} == set(CODES)
