"""lookahead-dsl: supervisory control of discrete-event systems.

The public Python API is re-exported here lazily (the first name used loads
it), so ``import lookahead_dsl`` stays cheap::

    import lookahead_dsl as la
    model = la.load("specs/paper_case_study.des")

``la.__all__`` lists the API (defined in :mod:`lookahead_dsl.api`);
``la.__version__`` is the installed distribution's version, the one in
``pyproject.toml``.
"""

_DISTRIBUTION = "lookahead-dsl"


def __getattr__(name: str) -> object:  # any name of the API, typed where .api defines it
    # ``import_module``, not ``from . import api``: that would ask this very hook for ``api``
    from importlib import import_module

    if name == "__version__":
        globals()[name] = value = _version()
        return value
    api = import_module(f"{__name__}.api")
    if name == "api":
        return api
    if name == "__all__":
        return list(api.__all__)
    if name in api.__all__:
        return getattr(api, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    from importlib import import_module

    return sorted([*import_module(f"{__name__}.api").__all__, "__version__"])


def _version() -> str:
    """The version of the installed distribution ("0+unknown" when the
    package runs from a source tree that was never installed)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(_DISTRIBUTION)
    except PackageNotFoundError:
        return "0+unknown"
