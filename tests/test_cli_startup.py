"""``lookahead check`` loads only the stages it uses: not the host, the
firmware templates, the pictures or networkx (whose import alone costs more
than the rest of a check). Counted by the modules loaded, not timed."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT

_CHILD = """
import json, sys
from lookahead_dsl.cli import main
status = main(sys.argv[1:])
print(json.dumps([status, sorted(sys.modules)]))
"""

# export/dot.py (the render command's --labels and --layout choices) is light; the pictures are not.
HEAVY = (
    "networkx",
    "jinja2",
    "graphviz",
    "asyncio",
    "lookahead_dsl.host",
    "lookahead_dsl.codegen",
    "lookahead_dsl.export.render",
    "lookahead_dsl.export.replay",
    "lookahead_dsl.online",
)


def _modules(*argv: str) -> tuple[int, list[str]]:
    done = subprocess.run([sys.executable, "-c", _CHILD, *argv], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    status, modules = json.loads(done.stdout.splitlines()[-1])
    return status, modules


def _loaded(modules: list[str], name: str) -> bool:
    return any(m == name or m.startswith(name + ".") for m in modules)


def test_check_of_the_case_study_loads_no_heavy_stage():
    status, modules = _modules("check", "specs/paper_case_study.des")
    assert status == 0
    assert [h for h in HEAVY if _loaded(modules, h)] == []
    assert _loaded(modules, "lookahead_dsl.warehouse")  # the robot models are built (E452)


def test_the_api_loads_when_a_command_uses_it():
    status, modules = _modules("synth", "specs/small_factory.des", "--json")
    assert status == 0
    assert _loaded(modules, "lookahead_dsl.export.replay")  # through lookahead_dsl.api
