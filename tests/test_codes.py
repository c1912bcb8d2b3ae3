"""Every diagnostic code means one thing: no two stages use the same code.

The language's codes live in ``semantics/codes.py`` (E0xx-E7xx, W0xx), the
warehouse compiler's in E45x/W40x, firmware E80x, the host E85x and the
files E9xx (formats/: E90x ADS, E92x libFAUDES .gen).  A code that two
stages raise for different reasons would send a user to the wrong page of
the docs.
"""

import re
from collections import defaultdict
from pathlib import Path

PKG = Path(__file__).resolve().parent.parent / "lookahead_dsl"
CODE = re.compile(r'"([EW]\d{3})"')

# Stages that share one family of codes on purpose.
SHARED = [
    {"syntax", "semantics"},  # the language: one catalogue, semantics/codes.py
    {"formats", "export", "cli"},  # file errors (E90x): the dispatcher reports write failures as E901
]


def _stage(path: Path) -> str:
    rel = path.relative_to(PKG).parts
    return rel[0].removesuffix(".py")


def test_no_code_is_used_by_two_unrelated_stages():
    users = defaultdict(set)
    for path in sorted(PKG.rglob("*.py")):
        for code in CODE.findall(path.read_text(encoding="utf-8")):
            users[code].add(_stage(path))
    clashes = {
        code: sorted(stages)
        for code, stages in users.items()
        if len(stages) > 1 and not any(stages <= group for group in SHARED)
    }
    assert not clashes, f"codes used by unrelated stages: {clashes}"


def test_the_scan_sees_the_codes():
    users = defaultdict(set)
    for path in sorted(PKG.rglob("*.py")):
        for code in CODE.findall(path.read_text(encoding="utf-8")):
            users[code].add(_stage(path))
    assert "semantics" in users["E201"] and "warehouse" in users["E452"] and "host" in users["E851"]
