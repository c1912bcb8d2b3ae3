"""examples/small_factory.py runs and reproduces TCT's log."""

import subprocess
import sys

from conftest import ROOT
from small_factory import small_factory

from lookahead_dsl.automata import isomorph
from lookahead_dsl.formats.ads import read_ads


def test_small_factory_example(tmp_path):
    r = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "small_factory.py"), str(tmp_path)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[:4] == ["FACT (9,24)", "SPEC (4,22)", "SUPER (12,24)", "SUPER controllable: True, nonblocking: True"]
    assert "  disable at 10: 13" in lines
    expected = small_factory()
    for name in ("MACH1", "MACH2", "FACT", "SPEC", "SUPER"):
        assert isomorph(read_ads(tmp_path / f"{name}.ADS"), expected[name]), name
    assert (tmp_path / "SUPER.dot").read_text().startswith('digraph "SUPER"')
