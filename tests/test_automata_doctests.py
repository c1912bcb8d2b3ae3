"""The examples in the kernel's docstrings run."""

import doctest
import importlib

import pytest

MODULES = ["automaton", "product", "structure", "truncation", "synthesis", "verification"]


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    module = importlib.import_module(f"lookahead_dsl.automata.{name}")
    result = doctest.testmod(module)
    assert result.attempted > 0
    assert result.failed == 0
