"""The code passes ``ruff check`` and ``ruff format --check`` under the
``[tool.ruff]`` settings of pyproject.toml (golden files and generated
programs are excluded there: they are compared byte for byte)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import ROOT, require_module

CONFIG = ROOT / "pyproject.toml"


def _ruff(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ruff", *args, "--config", str(CONFIG), "--no-cache"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )


def test_ruff_check_finds_nothing():
    """Every rule of the set, except the order of imports: that is
    formatting, applied with the formatter (the test below)."""
    require_module("ruff")
    done = _ruff("check", "--extend-ignore", "I001", "--output-format", "concise")
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_settings_catch_a_likely_bug(tmp_path):
    """The rule set is in force: a mutable default argument (bugbear's B006)
    and an unused import (F401) are reported."""
    require_module("ruff")
    bad = tmp_path / "bad.py"
    bad.write_text("import os\n\n\ndef f(x=[]):\n    return x\n", encoding="utf-8")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "ruff",
            "check",
            "--config",
            str(CONFIG),
            "--no-cache",
            "--output-format",
            "concise",
            str(bad),
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
    )
    assert done.returncode == 1 and "B006" in done.stdout and "F401" in done.stdout, done.stdout


# The code base is formatted in one commit, once every open branch has been
# merged (formatting first would conflict with each of them): `.ci/format`
# sorts the imports, runs the formatter and sets FORMATTED; until then the
# check below is expected to fail (and must: strict).
FORMATTED = True


@pytest.mark.xfail(not FORMATTED, strict=True, reason="the code base is formatted by .ci/format in one commit")
def test_the_code_is_formatted():
    require_module("ruff")
    imports = _ruff("check", "--select", "I", "--output-format", "concise")
    layout = _ruff("format", "--check")
    assert imports.returncode == 0 and layout.returncode == 0, imports.stdout + layout.stdout + "\nrun .ci/format"
