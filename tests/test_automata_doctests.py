"""The examples in the kernel's, the file readers', the grid's and the lane pictures' docstrings run and hold."""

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
EXPORT = ["lanes"]


@pytest.mark.parametrize(
    "name",
    [f"automata.{m}" for m in MODULES]
    + [f"formats.{m}" for m in FORMATS]
    + [f"warehouse.{m}" for m in WAREHOUSE]
    + [f"export.{m}" for m in EXPORT],
)
def test_doctests(name):
    module = importlib.import_module(f"lookahead_dsl.{name}")
    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0, result
    assert result.failed == 0
