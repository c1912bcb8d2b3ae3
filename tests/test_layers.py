"""Dependencies between stages point one way (docs/design.md, layering), checked with ast."""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parent.parent / "lookahead_dsl"

# A stage may import only the stages listed before it (and itself).
ORDER = [
    "diagnostics",
    "automata",
    "formats",
    "syntax",
    "semantics",
    "importers",
    "warehouse",
    "online",
    "export",
    "codegen",
    "host",
    "sweep",
    "api",
    "cli",
    "__main__",
]
# Stages that must not import one another even though the order allows it.
INDEPENDENT = {("automata", "diagnostics")}
# Each third-party library has one home.
HOMES = {
    "lark": "syntax",
    "jinja2": "codegen",
    "graphviz": "export",
    "dask": "sweep",
    "distributed": "sweep",
    "matplotlib": "sweep",
}


def _stage(path: Path) -> str:
    rel = path.relative_to(PKG)
    return rel.parts[0].removesuffix(".py") if rel.parts[0] != "__init__.py" else "api"


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = path.relative_to(PKG).parts[: -node.level]
                parts = list(base) + (node.module.split(".") if node.module else [])
                yield "lookahead_dsl." + ".".join(parts) if parts else "lookahead_dsl", node.lineno
            elif node.module:
                yield node.module, node.lineno
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno


def test_stages_import_only_earlier_stages():
    bad = []
    for path in sorted(PKG.rglob("*.py")):
        stage = _stage(path)
        if stage not in ORDER:
            bad.append(f"{path}: stage {stage} is not in the layer order")
            continue
        for mod, line in _imports(path):
            parts = mod.split(".")
            if parts[0] == "lookahead_dsl" and len(parts) > 1:
                other = parts[1]
                if other == stage:
                    continue
                if other not in ORDER or ORDER.index(other) > ORDER.index(stage) or (stage, other) in INDEPENDENT:
                    bad.append(f"{path.relative_to(PKG)}:{line}: {stage} imports {other}")
            home = HOMES.get(parts[0])
            if home and stage != home:
                bad.append(f"{path.relative_to(PKG)}:{line}: {parts[0]} belongs in {home}/")
    assert not bad, "\n".join(bad)


# --- import circles -------------------------------------------------------------------
# A circle of imports that run (at module level, or inside a function) ties
# modules that could not be read or tested apart; imports under
# `if TYPE_CHECKING:` do not run and are left out.
# The one circle left runs through a function-level import: the local reading
# (online/modular.py) builds the supervisor's Decision, which dispatches to it.
LAZY_CIRCLES = {("online/modular.py", "online/supervisor.py")}


def _module_file(pkg: Path, dotted: str) -> Path | None:
    """The file of module ``dotted`` inside ``pkg`` (its package's __init__.py), or None."""
    parts = dotted.split(".")
    if parts[0] != pkg.name:
        return None
    base = pkg.joinpath(*parts[1:])
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _is_type_checking(node: ast.stmt) -> bool:
    test = node.test if isinstance(node, ast.If) else None
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _runtime_imports(body: list[ast.stmt], top: bool):
    """(import node, whether it runs at module level) in ``body``, not under TYPE_CHECKING."""
    for node in body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node, top
        elif isinstance(node, ast.If) and _is_type_checking(node):
            yield from _runtime_imports(node.orelse, top)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield from _runtime_imports(node.body, False)
        else:
            for field in ("body", "orelse", "finalbody"):
                inner = getattr(node, field, None)
                if isinstance(inner, list):
                    yield from _runtime_imports(inner, top)
            for handler in getattr(node, "handlers", []):
                yield from _runtime_imports(handler.body, top)


def _targets(pkg: Path, path: Path, node: ast.Import | ast.ImportFrom) -> set[Path]:
    """The package's files that ``node`` in file ``path`` imports."""
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    else:
        if node.level:
            base = [pkg.name, *path.relative_to(pkg).parts[: -node.level]]
            module = ".".join(base + (node.module.split(".") if node.module else []))
        else:
            module = node.module or ""
        # `from package import name`: the submodule `name` when there is one
        names = [f"{module}.{a.name}" if _module_file(pkg, f"{module}.{a.name}") else module for a in node.names]
    return {f for f in (_module_file(pkg, n) for n in names) if f is not None and f != path}


def import_graph(pkg: Path, module_level_only: bool) -> dict[Path, set[Path]]:
    graph: dict[Path, set[Path]] = {}
    for path in sorted(pkg.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        graph[path] = set()
        for node, top in _runtime_imports(tree.body, True):
            if top or not module_level_only:
                graph[path] |= _targets(pkg, path, node)
    return graph


def circles(graph: dict[Path, set[Path]]) -> list[list[Path]]:
    """The strongly connected parts of ``graph`` with more than one file (Tarjan)."""
    index: dict[Path, int] = {}
    low: dict[Path, int] = {}
    stack: list[Path] = []
    found: list[list[Path]] = []

    def visit(v: Path) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                found.append(sorted(part))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _named(pkg: Path, part: list[Path]) -> tuple[str, ...]:
    return tuple(str(p.relative_to(pkg)) for p in part)


def test_no_module_level_import_circle():
    assert [_named(PKG, c) for c in circles(import_graph(PKG, module_level_only=True))] == []


def test_no_import_circle_but_the_named_one():
    found = {_named(PKG, c) for c in circles(import_graph(PKG, module_level_only=False))}
    assert found <= LAZY_CIRCLES, f"new import circles: {sorted(found - LAZY_CIRCLES)}"


def test_the_circle_check_finds_a_circle(tmp_path):
    pkg = tmp_path / "lookahead_dsl"
    (pkg / "export").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "export" / "__init__.py").write_text("")
    (pkg / "export" / "picture.py").write_text("from . import page\n")
    (pkg / "export" / "page.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .sheet import Sheet\n"
        "def html():\n    from .picture import svg\n"
    )
    (pkg / "export" / "sheet.py").write_text("from .page import html\n")
    assert circles(import_graph(pkg, module_level_only=True)) == []
    lazy = circles(import_graph(pkg, module_level_only=False))
    assert [_named(pkg, c) for c in lazy] == [("export/page.py", "export/picture.py")]
