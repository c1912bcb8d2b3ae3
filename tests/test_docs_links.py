"""The documentation's links lead somewhere, and the project cites only
its own files (no design notes or style guides that users do not have)."""

from __future__ import annotations

import re

from conftest import ROOT

PAGES = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
# Built from parts so that this file does not cite them either.
OUTSIDE = [name + ".md" for name in ("DE" + "SIGN", "ST" + "YLE")]


def _anchors(page) -> set[str]:
    """GitHub's anchors of a page's headings."""
    heads = re.findall(r"^#+ (.+)$", page.read_text(encoding="utf-8"), re.M)
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-") for h in heads}


def test_every_relative_link_and_anchor_exists():
    broken = []
    for page in PAGES:
        for target in LINK.findall(page.read_text(encoding="utf-8")):
            if re.match(r"[a-z]+:", target):
                continue  # a web address
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            if not dest.exists():
                broken.append(f"{page.name}: {target}")
            elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
                broken.append(f"{page.name}: {target} (no such heading)")
    assert broken == []


def test_nothing_cites_files_outside_the_project():
    found = []
    for folder in ("lookahead_dsl", "tests", "benchmarks", "docs", "examples", "specs", "grammar", ".ci"):
        for path in sorted((ROOT / folder).rglob("*")):
            if (
                path.is_file()
                and path.suffix in (".py", ".md", ".des", ".lark", ".j2", ".txt", "")
                and "__pycache__" not in path.parts
            ):
                text = path.read_text(encoding="utf-8", errors="replace")
                found += [f"{path.relative_to(ROOT)}: {name}" for name in OUTSIDE if name in text]
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        found += [f"{page.name}: {name}" for name in OUTSIDE if name in text]
    assert found == []
