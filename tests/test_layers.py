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
