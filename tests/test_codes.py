"""Every diagnostic code means one thing: the one catalogue (diagnostics/codes.py)
gives each code its family, and each family's codes are raised by its own
stages only.  A code that two stages raise for different reasons would send a
user to the wrong page of the docs.
"""

import re
from collections import defaultdict
from pathlib import Path

import pytest

from lookahead_dsl.diagnostics import Diagnostic
from lookahead_dsl.diagnostics.codes import CODES, FAMILIES, FAMILY, STAGES

PKG = Path(__file__).resolve().parent.parent / "lookahead_dsl"
CODE = re.compile(r'"([EW]\d{3})"')


def _stage(path: Path) -> str:
    return path.relative_to(PKG).parts[0].removesuffix(".py")


def _users() -> dict[str, set[str]]:
    """code -> the stages whose source spells it (the catalogue itself left out)."""
    users: dict[str, set[str]] = defaultdict(set)
    for path in sorted(PKG.rglob("*.py")):
        if path == PKG / "diagnostics" / "codes.py":
            continue
        for code in CODE.findall(path.read_text(encoding="utf-8")):
            users[code].add(_stage(path))
    return users


def test_every_code_in_the_source_is_in_the_catalogue():
    users = _users()
    assert {"semantics", "warehouse", "codegen", "host", "formats"} <= {s for st in users.values() for s in st}
    assert not set(users) - set(CODES), sorted(set(users) - set(CODES))


def test_every_catalogued_code_is_raised_somewhere():
    assert not set(CODES) - set(_users()), sorted(set(CODES) - set(_users()))


def test_each_family_is_raised_by_its_own_stages():
    wrong = {
        code: sorted(stages - STAGES[FAMILY[code]])
        for code, stages in _users().items()
        if code in FAMILY and not stages <= STAGES[FAMILY[code]]
    }
    assert not wrong, f"codes raised outside their family's stages: {wrong}"


def test_families_do_not_overlap_and_follow_their_numbering():
    assert sum(len(f) for f in FAMILIES.values()) == len(CODES)
    ranges = {
        "language": r"[EW]0|E[1-7]",
        "warehouse": r"E45|W40",
        "firmware": r"[EW]80",
        "host": r"E85",
        "files": r"[EW]9",
    }
    for name, family in FAMILIES.items():
        assert all(re.match(ranges[name], code) for code in family), name


def test_a_code_outside_the_catalogue_is_refused():
    with pytest.raises(KeyError, match="E999"):
        Diagnostic("E999", "no such code")
    assert Diagnostic("E452", "a path").code == "E452"
