"""lookahead-dsl: supervisory control of discrete-event systems.

The public Python API is :mod:`lookahead_dsl.api`; its names are re-exported
here lazily, so ``import lookahead_dsl`` stays cheap::

    import lookahead_dsl as la
    model = la.load("specs/paper_case_study.des")
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["api"]


def __getattr__(name: str) -> Any:
    # not ``from . import api``: that asks this very hook for ``api`` again
    api = importlib.import_module(f"{__name__}.api")
    if name == "api":
        return api
    try:
        return getattr(api, name)
    except AttributeError:
        raise AttributeError(f"module 'lookahead_dsl' has no attribute {name!r}") from None
