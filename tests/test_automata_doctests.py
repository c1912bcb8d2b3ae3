"""The examples in the kernel's, the file readers' and the grid's docstrings run."""

import doctest
import importlib

import pytest

MODULES = [
    "automaton",
    "product",
    "structure",
    "truncation",
    "synthesis",
    "verification",
    "minimize",
    "projection",
    "normality",
    "reduction",
    "observer",
]
FORMATS = ["ads", "condat", "gen", "gen_reader", "labels", "tokens"]
WAREHOUSE = ["free_grid", "grid"]


@pytest.mark.parametrize(
    "name",
    [f"automata.{m}" for m in MODULES] + [f"formats.{m}" for m in FORMATS] + [f"warehouse.{m}" for m in WAREHOUSE],
)
def test_doctests(name):
    module = importlib.import_module(f"lookahead_dsl.{name}")
    result = doctest.testmod(module)
    assert result.attempted > 0
    assert result.failed == 0
