"""``lookahead fmt``: the canonical layout of a ``.des`` file.

The formatter works on the parser's own tokens, comments included, so it can
never change what a file means: it only rewrites the space between tokens.

- one space between words, two between items that share a line
  (``idle -11-> busy  busy -10-> idle``); none inside ``(...)``, ``[...]``, around ``..``
  and before ``,``; ``{ a b }`` with inner spaces; two spaces before a
  trailing comment, and trailing comments on consecutive lines aligned;
- two spaces of indentation per open ``{``;
- the author's line breaks are kept; a line that continues an item lines up
  with the item's first argument (``storage 12 13`` / ``        32 33``);
- runs of blank lines become one, none just inside braces or at the ends;
- ``7x10`` becomes ``7 x 10`` and ``a-11->b`` becomes ``a -11-> b``.

>>> format_text("robot 1 {start 7   item 32 goal 70}  # r1")
'robot 1 { start 7  item 32  goal 70 }  # r1\\n'
"""

from __future__ import annotations

import dataclasses
import re
from typing import AbstractSet, Iterable

from lark import Token

from .grammar import token_line
from .nodes import Statement
from .parser import parse, tokens

_NO_SPACE_AFTER = {"(", "[", ".."}
_NO_SPACE_BEFORE = {")", "]", ",", ".."}
_TRANSITION = re.compile(r"(\w+)[ \t]*-[ \t]*(\w+)[ \t]*->[ \t]*(\w+)")
_DIMENSIONS = re.compile(r"([0-9]+)[ \t]*x[ \t]*([0-9]+)")


def format_text(text: str, file: str = "<string>") -> str:
    """The canonical text of a file; :class:`DiagnosticError` on a syntax error."""
    starts = _item_starts(parse(text, file).statements)
    toks = tokens(text, file)
    if not toks:
        return ""
    lines = _by_line(toks)
    out: list[tuple[str, str | None]] = []  # (code, trailing comment)
    depth = 0
    anchor: tuple[int, int] | None = None  # (indent, column of the 2nd token) of the last item line
    previous_line = 0
    for number, line in lines:
        first = line[0]
        closing = str(first) == "}"
        indent = 2 * max(depth - (1 if closing else 0), 0)
        body = _split(line, starts)
        if first.type == "COMMENT" or closing or (first.line, first.column) in starts:
            anchor = (indent, indent + _second_column(line, starts)) if first.type != "COMMENT" else anchor
        else:
            indent = anchor[1] if anchor is not None and anchor[1] > anchor[0] else indent + 4
        if out and number > previous_line + 1 and not out[-1][0].endswith("{") and not closing:
            out.append(("", None))
        out.append((" " * indent + body[0], body[1]))
        depth += sum(str(t) == "{" for t in line) - sum(str(t) == "}" for t in line)
        previous_line = number
    return "\n".join(_align_comments(out)) + "\n"


def _split(line: list[Token], starts: set[tuple[int, int]]) -> tuple[str, str | None]:
    """(the code of a line, its trailing comment or None)."""
    if len(line) > 1 and line[-1].type == "COMMENT":
        return _join(line[:-1], starts), _text(line[-1])
    return _join(line, starts), None


def _align_comments(lines: list[tuple[str, str | None]]) -> list[str]:
    """Trailing comments on consecutive lines start in one column."""
    out: list[str] = []
    run: list[tuple[str, str]] = []
    for code, comment in lines + [("", None)]:
        if comment is not None:
            run.append((code, comment))
            continue
        width = max((len(c) for c, _ in run), default=0)
        out += [c.ljust(width) + "  " + m for c, m in run]
        run = []
        out.append(code)
    return out[:-1]


def _by_line(toks: list[Token]) -> list[tuple[int, list[Token]]]:
    lines: dict[int, list[Token]] = {}
    for t in toks:
        lines.setdefault(token_line(t), []).append(t)
    return sorted(lines.items())


def _text(t: Token) -> str:
    s = str(t)
    if t.type == "TRANSITION":
        return _TRANSITION.sub(r"\1 -\2-> \3", s)
    if t.type == "DIMENSIONS":
        return _DIMENSIONS.sub(r"\1 x \2", s)
    if t.type == "COMMENT":
        return s.rstrip()
    return s


def _join(line: list[Token], starts: AbstractSet[tuple[int, int]] = frozenset()) -> str:
    out = ""
    prev: Token | None = None
    for t in line:
        gap = _gap(prev, t)
        if gap == " " and (t.line, t.column) in starts and str(prev) != "{":
            gap = "  "
        out += gap + _text(t)
        prev = t
    return out


def _gap(prev: Token | None, t: Token) -> str:
    if prev is None:
        return ""
    a, b = str(prev), str(t)
    if t.type == "COMMENT":
        return "  "
    if a in _NO_SPACE_AFTER or b in _NO_SPACE_BEFORE:
        return ""
    if b == "(" and prev.type == "NAME":
        return ""
    return " "


def _second_column(line: list[Token], starts: set[tuple[int, int]]) -> int:
    """Column (0-based, in the formatted line) where the line's 2nd token starts."""
    code = [t for t in line if t.type != "COMMENT"]
    if len(code) < 2:
        return 0
    return len(_join(code[:2], starts)) - len(_text(code[1]))


def _item_starts(statements: Iterable[Statement]) -> set[tuple[int, int]]:
    """Where each statement and each block item (a node in a field named
    ``items``) begins, as opposed to a continuation."""
    found: set[tuple[int, int]] = set()

    def visit(node: object, starts: bool) -> None:
        if isinstance(node, tuple):
            for child in node:
                visit(child, starts)
            return
        if not dataclasses.is_dataclass(node) or isinstance(node, type):
            return
        if starts:
            span = getattr(node, "span")  # noqa: B009 - every node has one; mypy sees a bare dataclass
            found.add((span.line, span.col))
        for f in dataclasses.fields(node):
            visit(getattr(node, f.name), f.name == "items")

    for s in statements:
        visit(s, True)
    return found
