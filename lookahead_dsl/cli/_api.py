"""The public API for the sub-commands, imported when first used.

Building the parser imports every sub-command module, so a module-level
``from .. import api`` would make ``lookahead check`` import the host, the
firmware templates and the pictures (asyncio, jinja2, graphviz) it never
uses.  :data:`api` is :mod:`lookahead_dsl.api` loaded on first attribute
access instead (:class:`importlib.util.LazyLoader`); a sub-command module
writes::

    if TYPE_CHECKING:
        from .. import api
    else:
        from ._api import api
"""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType

API = "lookahead_dsl.api"


def lazy_module(name: str) -> ModuleType:
    """``name`` as a module that runs its code on first attribute access
    (the module itself when it is imported already)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec(name)
    assert spec is not None and spec.loader is not None, f"{name} is part of this package"
    loader = importlib.util.LazyLoader(spec.loader)
    spec.loader = loader
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    loader.exec_module(module)
    return module


api = lazy_module(API)
