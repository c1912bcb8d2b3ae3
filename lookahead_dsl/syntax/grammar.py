"""Finding and building the grammar (``grammar/des.lark``).

Installed, the grammar is package data of ``lookahead_dsl.grammar``; in a
source tree without install it is read from the repository's ``grammar/``.
"""

from __future__ import annotations

import importlib.resources
from functools import lru_cache
from pathlib import Path

from lark import Lark, Token

from ..diagnostics import Span

GRAMMAR_FILE = "des.lark"


def grammar_text() -> str:
    """The text of ``des.lark``, from the installed package or the source tree."""
    try:
        return importlib.resources.files("lookahead_dsl.grammar").joinpath(GRAMMAR_FILE).read_text(
            encoding="utf-8"
        )
    except (ModuleNotFoundError, FileNotFoundError):
        source = Path(__file__).resolve().parents[2] / "grammar" / GRAMMAR_FILE
        return source.read_text(encoding="utf-8")


def token_span(file: str, tok: Token) -> Span:
    """Where a token the lexer made lies in ``file``.

    lark types a token's position as optional (a token built by hand has
    none); every token the lexer hands out has one.
    """
    line, col, end_line, end_col = tok.line, tok.column, tok.end_line, tok.end_column
    assert line is not None and col is not None and end_line is not None and end_col is not None, (
        f"token {tok!r} has no position: it did not come from the lexer"
    )
    return Span(file, line, col, end_line, end_col)


def token_line(tok: Token) -> int:
    """The line a token the lexer made starts on."""
    assert tok.line is not None, f"token {tok!r} has no position: it did not come from the lexer"
    return tok.line


def token_offsets(tok: Token) -> tuple[int, int]:
    """(start, end) character offsets of a token the lexer made."""
    start, end = tok.start_pos, tok.end_pos
    assert start is not None and end is not None, f"token {tok!r} has no offsets: it did not come from the lexer"
    return start, end


class TooManyTokens(Exception):
    """The text has more tokens than the parse may keep; ``token`` is the first one over."""

    def __init__(self, token: Token) -> None:
        super().__init__(token)
        self.token = token


class CommentSink:
    """Collects the comments the lexer skips, for the formatter.

    Comments count toward a parse's token limit: a file of comments alone
    must not fill the memory either (``limit``: the most it may collect).
    """

    def __init__(self) -> None:
        self.comments: list[Token] = []
        self.limit: int | None = None

    def __call__(self, token: Token) -> Token:
        self.comments.append(token)
        if self.limit is not None and len(self.comments) > self.limit:
            raise TooManyTokens(token)
        return token


COMMENTS = CommentSink()


@lru_cache(maxsize=1)
def lark_parser() -> Lark:
    """The LALR parser, built once per process."""
    return Lark(
        grammar_text(),
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
        maybe_placeholders=True,
        lexer_callbacks={"COMMENT": COMMENTS},
    )


@lru_cache(maxsize=1)
def keywords() -> frozenset[str]:
    """Every word the grammar reserves somewhere (``robot``, ``north``, ...)."""
    return frozenset(
        t.pattern.value
        for t in lark_parser().terminals
        if t.pattern.type == "str" and t.pattern.value.isidentifier()
    )
