"""The wheel holds everything the package reads at run time, and works installed.

The source is copied to a temporary folder and built there (the worktree
stays clean); the wheel must hold the grammar, every codegen template and
stub; installed with ``pip install --target`` it must check a spec and write
firmware from a folder outside the repository, reading its grammar and
templates from the installed package (in an installed tree the source-tree
fallback of :func:`lookahead_dsl.syntax.grammar.grammar_text` does not exist).
Offline when setuptools and wheel are at hand; otherwise pip fetches them
(build isolation), which CI can do.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from conftest import ROOT

SPEC = ROOT / "specs" / "paper_case_study.des"


def _pip(*args: str, cwd: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "pip", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=180,
        env=dict(os.environ, PIP_DISABLE_PIP_VERSION_CHECK="1"),
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    junk = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build", "dist")
    for name in ("lookahead_dsl", "grammar"):
        shutil.copytree(ROOT / name, src / name, ignore=junk)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    offline = all(importlib.util.find_spec(m) for m in ("setuptools", "wheel"))
    flags = ["--no-build-isolation", "--no-index"] if offline else []
    _pip("wheel", "--no-deps", *flags, "-w", str(tmp / "dist"), str(src), cwd=tmp)
    (built,) = (tmp / "dist").glob("lookahead_dsl-*.whl")
    return built


def _packaged(folder: str, pattern: str) -> set[str]:
    return {p.relative_to(ROOT).as_posix() for p in (ROOT / folder).glob(pattern)}


def test_the_wheel_holds_grammar_templates_and_stubs(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "lookahead_dsl/grammar/des.lark" in names
    templates = _packaged("lookahead_dsl/codegen/templates", "*.j2")
    stubs = _packaged("lookahead_dsl/codegen/stubs", "*.pyi")
    assert templates and stubs
    assert templates | stubs <= names, sorted((templates | stubs) - names)
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "lookahead_dsl").rglob("*.py")}
    assert modules <= names, f"sub-packages missing from pyproject's packages: {sorted(modules - names)}"
    assert not [n for n in names if n.startswith(("tests/", "specs/")) or "__pycache__" in n]


def test_the_installed_wheel_checks_a_spec_outside_the_repo(wheel, tmp_path):
    site = tmp_path / "site"
    _pip("install", "--no-deps", "--no-index", "--target", str(site), str(wheel), cwd=tmp_path)
    work = tmp_path / "elsewhere"
    work.mkdir()
    shutil.copy(SPEC, work / SPEC.name)
    env = dict(os.environ, PYTHONPATH=str(site))
    where = subprocess.run(
        [
            sys.executable,
            "-c",
            "import lookahead_dsl.syntax.grammar as g, importlib.resources as r; "
            "print(g.__file__); print(r.files('lookahead_dsl.grammar').joinpath('des.lark'))",
        ],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    module, grammar = where.stdout.split()
    assert Path(module).is_relative_to(site) and Path(grammar).is_relative_to(site), where.stdout
    script = site / "bin" / "lookahead"
    command = [str(script)] if script.exists() else [sys.executable, "-m", "lookahead_dsl"]
    check = subprocess.run(
        [*command, "check", SPEC.name], cwd=work, env=env, capture_output=True, text=True, timeout=60
    )
    assert check.returncode == 0, check.stderr
    assert check.stdout.startswith(f"{SPEC.name}: ok (3 robots, 7x10 grid")
    firmware = subprocess.run(
        [*command, "firmware", SPEC.name, "-o", "fw"], cwd=work, env=env, capture_output=True, text=True, timeout=60
    )
    assert firmware.returncode == 0, firmware.stderr
    assert (work / "fw" / "robot3" / "main.py").read_text(encoding="utf-8").startswith("#!")
