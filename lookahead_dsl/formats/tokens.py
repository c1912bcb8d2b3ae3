"""libFAUDES token streams: the text of a ``.gen`` file as a flat list of tokens.

libFAUDES writes two layouts, both read here: its token format
(``<Alphabet> alpha +C+ beta </Alphabet>``, ``%`` comments) and XML
(``<Event name="alpha"><Controllable/></Event>``).  A token is a begin tag
with its attributes, an end tag (a self-closing tag gives both), a word or a
quoted string; each carries its offset in the text, which :class:`Positions`
turns into a line and column when a message needs one.  The scan is one
regular expression over the text, so nesting costs no stack.

>>> [(t.kind, t.text) for t in tokenize('<A n="x">\\n b "c d" % note\\n</A><E/>', "f.gen")]
[('begin', 'A'), ('word', 'b'), ('string', 'c d'), ('end', 'A'), ('begin', 'E'), ('end', 'E')]
>>> Positions("ab\\ncd").span("f", Token("word", "cd", 3))
Span(file='f', line=2, col=1, end_line=2, end_col=3)
"""

from __future__ import annotations

import bisect
import html
import re
from typing import NamedTuple

from ..diagnostics import Diagnostic, DiagnosticError, Span

_NAME = r"[A-Za-z_][\w.:-]*"
_TOKEN = re.compile(
    rf"""
      (?P<skip>\s+|%[^\n]*|<!--.*?-->|<[?!][^>]*>)
    | </\s*(?P<end>{_NAME})\s*>
    | <(?P<begin>{_NAME})(?P<attrs>(?:\s+{_NAME}\s*=\s*"[^"<]*")*)\s*(?P<empty>/?)>
    | "(?P<string>[^"\n]*)"
    | (?P<word>[^\s<>"%]+)
    | (?P<bad>.)
    """,
    re.X | re.S,
)
_ATTR = re.compile(rf'({_NAME})\s*=\s*"([^"<]*)"')


class Token(NamedTuple):
    kind: str  # "begin", "end", "word" or "string"
    text: str
    offset: int  # of its first character (`<`, the opening quote)
    attrs: dict[str, str] | None = None


class Positions:
    """Offsets in one text as 1-based lines and columns."""

    def __init__(self, text: str):
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def line_col(self, offset: int) -> tuple[int, int]:
        line = bisect.bisect_right(self.starts, offset)
        return line, offset - self.starts[line - 1] + 1

    def span(self, file: str, token: Token) -> Span:
        line, col = self.line_col(token.offset)
        width = max(1, len(token.text) + (2 if token.kind == "string" else 0))
        return Span(file, line, col, line, col + width)


def tokenize(text: str, filename: str) -> list[Token]:
    """Every token of ``text``; :class:`DiagnosticError` E921 at the first
    character that starts none (a lone ``<``, an unclosed string)."""
    tokens: list[Token] = []
    append = tokens.append
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup
        if kind == "skip":
            continue
        if kind == "word" or kind == "string" or kind == "end":
            append(Token(kind, m.group(kind), m.start()))
        elif kind == "bad":
            raise _bad(text, m.start(), filename)
        else:
            attrs = {k: html.unescape(v) for k, v in _ATTR.findall(m.group("attrs"))}
            append(Token("begin", m.group("begin"), m.start(), attrs))
            if m.group("empty"):
                append(Token("end", m.group("begin"), m.start()))
    return tokens


def _bad(text: str, offset: int, filename: str) -> DiagnosticError:
    line, col = Positions(text).line_col(offset)
    if text[offset] == '"':
        message, hint = "a string that is not closed on its line", 'close it: `"my event"`'
    else:
        message = f"`{_shown(text[offset : offset + 12])}` is not a tag"
        hint = 'a tag is `<Name>`, `</Name>` or `<Name attribute="value"/>`'
    return DiagnosticError(Diagnostic("E921", message, Span(filename, line, col, line, col + 1), hint))


def _shown(text: str) -> str:
    """``text`` fit for a message: its first line, control characters escaped."""
    text = text.split("\n", 1)[0]
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
