"""Every ```des example in docs/language.md checks clean and is formatted."""

from __future__ import annotations

import re

import pytest
from conftest import ROOT

from lookahead_dsl.api import format_text
from lookahead_dsl.semantics import check_text

DOC = ROOT / "docs" / "language.md"
BLOCKS = re.findall(r"^```des\n(.*?)^```$", DOC.read_text(encoding="utf-8"), re.S | re.M)


def test_the_reference_has_examples():
    assert len(BLOCKS) >= 10


@pytest.mark.parametrize("block", BLOCKS, ids=[f"example{i + 1}" for i in range(len(BLOCKS))])
def test_example_checks_clean(block):
    model, diagnostics = check_text(block, str(DOC))
    errors = [d.render(block) for d in diagnostics if d.severity == "error"]
    assert model is not None and not errors, "\n".join(errors)
    assert format_text(block, str(DOC)) == block


README = ROOT / "README.md"
README_BLOCKS = re.findall(r"^```des\n(.*?)^```$", README.read_text(encoding="utf-8"), re.S | re.M)


def test_the_readme_example_checks_clean_and_says_what_the_spec_says():
    from lookahead_dsl.api import load

    assert README_BLOCKS, "README.md has no ```des example"
    for block in README_BLOCKS:
        model, diagnostics = check_text(block, str(README))
        assert model is not None and not [d for d in diagnostics if d.severity == "error"]
        spec = load(str(ROOT / "specs" / "paper_case_study.des"))
        assert model.robots == spec.robots and model.warehouse == spec.warehouse


def test_the_path_limit_example_is_what_check_prints():
    """The E309 example of the limits section is the golden case's output."""
    golden = (ROOT / "tests" / "cases" / "check" / "path_work_over_limit.err").read_text(encoding="utf-8")
    example = "".join(golden.splitlines(True)[:4])  # the diagnostic, without the summary line
    assert "error[E309]" in example and example in DOC.read_text(encoding="utf-8")
