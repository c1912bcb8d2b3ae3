"""The suite loads its helpers once: from ``conftest`` (the module pytest
loads), never also as ``tests.conftest`` (two copies, two sets of state)."""

import sys


def test_the_tests_load_their_helpers_once():
    assert "conftest" in sys.modules
    assert "tests.conftest" not in sys.modules
