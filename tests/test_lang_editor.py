"""The VS Code grammar (editors/vscode) is valid JSON and knows every keyword."""

from __future__ import annotations

import json
import re

from conftest import ROOT

from lookahead_dsl.syntax.grammar import keywords

EDITOR = ROOT / "editors" / "vscode"


def _patterns(node) -> list[str]:
    if isinstance(node, dict):
        own = [node["match"]] if isinstance(node.get("match"), str) else []
        return own + [p for v in node.values() for p in _patterns(v)]
    if isinstance(node, list):
        return [p for v in node for p in _patterns(v)]
    return []


def test_textmate_grammar_covers_every_keyword():
    grammar = json.loads((EDITOR / "syntaxes" / "des.tmLanguage.json").read_text(encoding="utf-8"))
    words: set[str] = set()
    for pattern in _patterns(grammar["repository"]):
        re.compile(pattern)
        for group in re.findall(r"\\b\(([a-z|_]+)\)", pattern):
            words.update(group.split("|"))
    assert keywords() <= words, sorted(keywords() - words)


def test_extension_manifest_points_at_the_grammar():
    manifest = json.loads((EDITOR / "package.json").read_text(encoding="utf-8"))
    path = manifest["contributes"]["grammars"][0]["path"]
    assert (EDITOR / path).is_file()
    assert manifest["contributes"]["languages"][0]["extensions"] == [".des"]
    json.loads((EDITOR / "language-configuration.json").read_text(encoding="utf-8"))
