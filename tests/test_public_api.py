"""``import lookahead_dsl as la``: a clean, lazy namespace and one version."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
import types
from importlib.metadata import version

import pytest
from conftest import ROOT, run_cli

import lookahead_dsl as la
from lookahead_dsl import api


def test_dir_shows_the_api_and_the_version_only():
    assert dir(la) == sorted([*api.__all__, "__version__"])
    assert la.__all__ == api.__all__ and len(set(la.__all__)) == len(la.__all__)


def test_every_public_name_resolves_and_none_is_a_module():
    for name in la.__all__:
        value = getattr(la, name)
        assert not isinstance(value, types.ModuleType), name
        assert value is getattr(api, name)


def test_star_import_gives_the_api():
    scope: dict = {}
    exec("from lookahead_dsl import *", scope)
    assert sorted(k for k in scope if k != "__builtins__") == sorted(la.__all__)


def test_internal_names_are_not_reachable_through_the_package():
    for name in ("run_json_text", "replay_svg", "importlib", "annotations", "Any"):
        with pytest.raises(AttributeError, match=f"no attribute '{name}'"):
            getattr(la, name)


def test_import_loads_nothing_of_the_api():
    """``import lookahead_dsl`` alone imports none of the stages or libraries."""
    code = (
        "import sys, lookahead_dsl; print(sorted(m for m in sys.modules if m.startswith("
        "('lookahead_dsl.', 'lark', 'networkx', 'graphviz', 'jinja2', 'importlib.metadata', 'typing'))))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_what_the_examples_and_docs_use_is_public():
    used = set()
    for path in [
        *ROOT.glob("examples/*.py"),
        *ROOT.glob("examples/*.ipynb"),
        *ROOT.glob("docs/*.md"),
        ROOT / "README.md",
    ]:
        used |= set(re.findall(r"\bla\.([A-Za-z_]\w*)", path.read_text(encoding="utf-8")))
    assert used, "no example uses la."
    assert used - {"__version__", "__all__"} <= set(la.__all__), sorted(used - set(la.__all__))


def test_the_version_is_pyproject_s():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert la.__version__ == project["version"] == version("lookahead-dsl"), (
        "the installed metadata is stale: pip install -e . again"
    )


def test_lookahead_version_prints_it():
    done = run_cli("--version")
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"lookahead {la.__version__}\n"


DOC = ROOT / "docs" / "python.md"


def test_the_names_the_api_page_lists_are_public():
    rows = [
        line.split("|")[2]
        for line in DOC.read_text(encoding="utf-8").splitlines()
        if line.startswith("| ") and line.count("|") == 4
    ]
    listed = {name for row in map(_outside_brackets, rows) for name in re.findall(r"`(\w+)`", row)}
    assert len(listed) > 40 and listed <= set(la.__all__), sorted(listed - set(la.__all__))


def _outside_brackets(text: str) -> str:
    """``text`` without its parenthesised asides (the attributes of a result)."""
    while (shorter := re.sub(r"\([^()]*\)", "", text)) != text:
        text = shorter
    return text


def test_the_api_page_example_runs(monkeypatch):
    (block,) = re.findall(r"^```python\n(.*?)^```$", DOC.read_text(encoding="utf-8"), re.S | re.M)
    monkeypatch.chdir(ROOT)
    scope: dict = {}
    exec(compile(block, str(DOC), "exec"), scope)
    assert scope["page"].startswith(b"<!DOCTYPE html>")
