"""Finding and building the grammar (``grammar/des.lark``).

Installed, the grammar is package data of ``lookahead_dsl.grammar``; in a
source tree without install it is read from the repository's ``grammar/``.
"""

from __future__ import annotations

import hashlib
import importlib.resources
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from functools import lru_cache
from pathlib import Path
from typing import Any

import lark
from lark import Lark, Token

from ..diagnostics import Span

GRAMMAR_FILE = "des.lark"


def grammar_text() -> str:
    """The text of ``des.lark``, from the installed package or the source tree."""
    try:
        return importlib.resources.files("lookahead_dsl.grammar").joinpath(GRAMMAR_FILE).read_text(encoding="utf-8")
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
    """Collects the comments the lexer skips in one parse, for the formatter.

    Comments count toward a parse's token limit: a file of comments alone
    must not fill the memory either (``limit``: the most it may collect).
    """

    def __init__(self, limit: int | None = None) -> None:
        self.comments: list[Token] = []
        self.limit = limit

    def __call__(self, token: Token) -> Token:
        self.comments.append(token)
        if self.limit is not None and len(self.comments) > self.limit:
            raise TooManyTokens(token)
        return token


# The sink of the parse running in this context (thread, task): the parser is
# built once with one lexer callback, and each parse brings its own sink, so
# parses in two threads, or one inside another, keep their comments apart.
_SINK: ContextVar[CommentSink | None] = ContextVar("comment_sink", default=None)


@contextmanager
def collecting_comments(limit: int | None = None) -> Iterator[CommentSink]:
    """Collect the comments lexed inside the ``with`` block into a new sink."""
    sink = CommentSink(limit)
    reset = _SINK.set(sink)
    try:
        yield sink
    finally:
        _SINK.reset(reset)


def _comment(token: Token) -> Token:
    """The lexer's callback for comments: into the current parse's sink."""
    sink = _SINK.get()
    return sink(token) if sink is not None else token


@lru_cache(maxsize=1)
def lark_parser() -> Lark:
    """The LALR parser, built once per process.

    lark's analysis of the grammar is kept in the user's cache folder
    (:func:`grammar_cache`), so a later process loads it rather than
    building the tables again.
    """
    text = grammar_text()
    options: dict[str, Any] = dict(
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
        maybe_placeholders=True,
        lexer_callbacks={"COMMENT": _comment},
    )
    cache = grammar_cache(text)
    if cache is None:
        return Lark(text, **options)
    if cache.is_file():
        return Lark(text, cache=str(cache), **options)
    # Built into a file of this process's own and renamed into place, so a
    # process reading the cache never sees a half-written one.
    partial = cache.with_name(f"{cache.name}.{os.getpid()}.partial")
    parser = Lark(text, cache=_PartialCache(partial, cache), **options)
    try:
        os.replace(partial, cache)
    except OSError:
        partial.unlink(missing_ok=True)
    return parser


class _PartialCache(str):
    """The partial file's path, for lark to write to, that reads as the cache
    file's path in lark's digest of its options: lark writes that digest into
    the file and loads the file only when a later process's digest (made with
    the cache file's path) matches, so a digest made with the partial name
    would make the next process build the tables again (and write the file
    once more, in place)."""

    final: str

    def __new__(cls, partial: Path, final: Path) -> _PartialCache:
        path = super().__new__(cls, str(partial))
        path.final = str(final)
        return path

    def __str__(self) -> str:
        return self.final

    def __reduce__(self) -> tuple[type[str], tuple[str]]:
        return str, (self.final,)  # lark keeps its options in the file: a plain string there


def grammar_cache(text: str) -> Path | None:
    """Where lark's tables for ``text`` are cached, or None when there is no
    private folder for them (``LOOKAHEAD_CACHE=off`` turns the cache off).

    The folder is ``$XDG_CACHE_HOME/lookahead-dsl`` (``~/.cache/lookahead-dsl``),
    made readable by its owner only: lark's cache is a pickle, and loading one
    that someone else could write would run their code.  The file's name
    holds a digest of the grammar and the lark and Python versions; lark also
    checks a digest inside it before using it.
    """
    if os.environ.get("LOOKAHEAD_CACHE", "").lower() in ("off", "0", "no"):
        return None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    if not os.path.isabs(base):  # no home folder (or a relative setting): no cache in the working folder
        return None
    folder = Path(base) / "lookahead-dsl"
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        info = folder.stat()
    except OSError:
        return None
    if info.st_uid != getattr(os, "getuid", lambda: info.st_uid)() or info.st_mode & 0o077:
        return None
    key = f"{text}\0{lark.__version__}\0{sys.version_info[:2]}".encode()
    return folder / f"des-{hashlib.sha256(key).hexdigest()[:20]}.lark"


@lru_cache(maxsize=1)
def keywords() -> frozenset[str]:
    """Every word the grammar reserves somewhere (``robot``, ``north``, ...)."""
    return frozenset(
        t.pattern.value for t in lark_parser().terminals if t.pattern.type == "str" and t.pattern.value.isidentifier()
    )
