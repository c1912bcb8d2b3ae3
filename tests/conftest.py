"""Shared test helpers: golden files, required tools, running the CLI."""

from __future__ import annotations

import difflib
import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def pytest_addoption(parser):
    parser.addoption(
        "--update-golden",
        action="store_true",
        default=False,
        help="rewrite expected (golden) files from the current output",
    )


@pytest.fixture
def update_golden(request) -> bool:
    return request.config.getoption("--update-golden")


def check_golden(path: Path, actual: str, update: bool) -> None:
    """Compare ``actual`` to the golden file ``path`` (missing means empty).

    With ``--update-golden`` the file is rewritten (removed when empty).
    """
    path = Path(path)
    if update:
        if actual:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(actual, encoding="utf-8")
        elif path.exists():
            path.unlink()
        return
    expected = path.read_text(encoding="utf-8") if path.exists() else ""
    if actual != expected:
        diff = "".join(difflib.unified_diff(expected.splitlines(True), actual.splitlines(True), str(path), "actual"))
        rel = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
        pytest.fail(
            f"{rel} differs:\n{diff}\naccept with: python -m pytest --update-golden -k {path.stem}",
            pytrace=False,
        )


def require_tool(name: str) -> str:
    """Path of an executable; skip locally when missing, fail in CI."""
    found = shutil.which(name) or (
        str(Path(sys.executable).parent / name) if (Path(sys.executable).parent / name).exists() else None
    )
    if found:
        return found
    msg = f"missing tool `{name}` (install it: see .ci/run)"
    if IN_CI:
        pytest.fail(msg + " -- CI must have it", pytrace=False)
    pytest.skip(msg)


def require_module(name: str):
    """Import a peer library; skip locally when missing, fail in CI."""
    if importlib.util.find_spec(name) is None:
        msg = f"missing Python package `{name}` (pip install -e '.[test]')"
        if IN_CI:
            pytest.fail(msg + " -- CI must have it", pytrace=False)
        pytest.skip(msg)
    return importlib.import_module(name)


def run_cli(*args: str, cwd: Path | None = None, input: str | None = None, timeout: float = 300):
    """Run ``python -m lookahead_dsl ARGS`` as a user would; returns CompletedProcess."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(
        [sys.executable, "-m", "lookahead_dsl", *map(str, args)],
        cwd=cwd or ROOT,
        input=input,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )
