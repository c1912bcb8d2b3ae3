"""The package type-checks with mypy under the ``[tool.mypy]`` settings of
pyproject.toml (the EV3 stubs are checked with the generated firmware)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from conftest import ROOT, require_module

CONFIG = ROOT / "pyproject.toml"


def _mypy(cache: Path, *targets: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("MYPYPATH", "MYPY_CONFIG_FILE_DIR")}
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(CONFIG), "--cache-dir", str(cache), *targets],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )


def test_the_package_has_no_type_errors(tmp_path):
    require_module("mypy")
    done = _mypy(tmp_path / "cache", "lookahead_dsl")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Success: no issues found" in done.stdout, done.stdout


def test_the_settings_check_the_bodies_of_unannotated_functions(tmp_path):
    """``check_untyped_defs``: without it an error in an unannotated function
    would pass unseen, and so would the package's own."""
    require_module("mypy")
    bad = tmp_path / "untyped.py"
    bad.write_text("def f(x):\n    return len(3)\n", encoding="utf-8")
    done = _mypy(tmp_path / "cache", str(bad))
    assert done.returncode == 1 and 'Argument 1 to "len"' in done.stdout, done.stdout + done.stderr


def test_a_type_ignore_that_silences_nothing_is_an_error(tmp_path):
    """``warn_unused_ignores``: an ignore outlives the error it was for only unseen."""
    require_module("mypy")
    stale = tmp_path / "stale.py"
    stale.write_text("def f(x: int) -> int:\n    return x  # type: ignore[return-value]\n", encoding="utf-8")
    done = _mypy(tmp_path / "cache", str(stale))
    assert done.returncode == 1 and "unused-ignore" in done.stdout, done.stdout + done.stderr


def test_every_stage_refuses_an_unannotated_function(tmp_path):
    """``disallow_untyped_defs`` holds for the whole package: a stage whose
    functions were annotated late (online/, host/, export/, ...) as much as
    the first ones and the package's own modules."""
    require_module("mypy")
    stages = ("cli", "host", "online", "export", "warehouse", "formats")
    (tmp_path / "lookahead_dsl").mkdir()
    (tmp_path / "lookahead_dsl" / "__init__.py").write_text("", encoding="utf-8")
    loose = ["lookahead_dsl/loose.py"]
    for stage in stages:
        folder = tmp_path / "lookahead_dsl" / stage
        folder.mkdir()
        (folder / "__init__.py").write_text("", encoding="utf-8")
        loose.append(f"lookahead_dsl/{stage}/loose.py")
    for path in loose:
        (tmp_path / path).write_text("def f(x):\n    return x\n", encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k not in ("MYPYPATH", "MYPY_CONFIG_FILE_DIR")}
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(CONFIG), "--cache-dir", str(tmp_path / "cache"), *loose],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=300,
    )
    flagged = [line for line in done.stdout.splitlines() if "no-untyped-def" in line]
    assert sorted(line.split(":")[0] for line in flagged) == sorted(loose), done.stdout + done.stderr
