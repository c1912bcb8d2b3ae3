"""Text -> syntax tree, stopping at the first syntax error.

Syntax errors are told in a user's words: lark's terminal names are mapped to
what a person would call them (``a number``, `` `}` ``, ``a new statement``),
a misspelled keyword gets a did-you-mean, and a few common mistakes are
recognised by example (``UnexpectedInput.match_examples``).

Limits, checked token by token as the lexer hands them out: a number has at
most :data:`MAX_DIGITS` digits (E006) and a parse keeps at most
:data:`MAX_TOKENS` tokens, comments included (E007).
"""

from __future__ import annotations

import re
from collections.abc import Iterable

import lark
from lark import Token
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken, VisitError
from lark.parsers.lalr_interactive_parser import InteractiveParser

from ..diagnostics import Diagnostic, DiagnosticError, Span, did_you_mean
from .grammar import TooManyTokens, collecting_comments, lark_parser, token_offsets, token_span
from .tree import ToNodes, Tree

MAX_DIGITS = 9
MAX_TOKENS = 100_000
# Tokens whose digit runs are numbers (a name like `s123` is no number).
_NUMBERS = ("INT", "FLOAT", "DIMENSIONS", "TRANSITION")

# What a person calls each named terminal.
FRIENDLY = {
    "INT": "a number",
    "FLOAT": "a decimal number",
    "NAME": "a name",
    "STRING": 'a "quoted string"',
    "TRANSITION": "a transition like `idle -11-> busy`",
    "DIMENSIONS": "rows x columns like `7 x 10`",
    "$END": "the end of the file",
}
# Keywords that begin a top-level statement: listed together as one choice.
STATEMENT_KEYWORDS = (
    "include",
    "const",
    "warehouse",
    "events",
    "robot",
    "mutex",
    "lookahead",
    "host",
    "layout",
    "calibration",
    "at",
    "automaton",
    "plant",
    "spec",
    "supervisor",
)

# Punctuation the language does without, and what to write instead.
NOT_NEEDED = {
    ",": "separate items with spaces, not commas (commas only go between call arguments)",
    ";": "no `;` is needed: a statement ends where the next begins",
    ":": "no `:` is needed: write `name value`, e.g. `north 1`",
    "=": "settings are written `name value`, without `=`",
}

# Common mistakes, recognised by the parser state they leave (match_examples).
MISTAKES = {
    ("grid needs rows `x` columns", "write it as `grid 7 x 10`"): [
        "warehouse { grid 7 10 }",
        "warehouse { grid 7 }",
    ],
    ("a robot needs its number", "write `robot 1 { start 7 item 32 goal 70 }`"): [
        "robot { start 1 }",
    ],
    ("an event needs its TCT number first", "write `events { 11 start 10 finish }`"): [
        "automaton A { events { start } }",
        "automaton A { events { start 11 } }",
    ],
    ("a transition is written `source -event-> target`", "for example `idle -11-> working`"): [
        "automaton A { states a b  a 11 b }",
        "automaton A { states a b  a -> b }",
        "automaton A { a - 11 > b }",
        "automaton A { states a b a -11 b }",
    ],
    ("`at step K` is followed by `robot N { ... }`, `fail robot N` or `block CELLS`", None): [
        "at step 3 robot 4 fail",
        "at step 3 foo",
        "at step 3 { }",
    ],
    ("a composition is written `NAME = op(ARGS)`", "for example `plant FACT = sync(MACH1, MACH2)`"): [
        "plant FACT sync(A, B)",
        "plant = sync(A)",
        "plant P = sync A",
    ],
}


def parse(text: str, file: str = "<string>", max_tokens: int = MAX_TOKENS) -> Tree:
    """Parse ``text``; raise :class:`DiagnosticError` at the first syntax error
    or past ``max_tokens`` tokens (the part of the limit an include may still use)."""
    raw, found, comments = _run(text, file, max_tokens)
    try:
        statements = ToNodes(file).transform(raw)
    except VisitError as exc:  # a bug in ToNodes, never the user's input
        raise exc.orig_exc from None
    return Tree(file, statements, comments, len(found) + len(comments))


def tokens(text: str, file: str = "<string>") -> list[Token]:
    """Every token of ``text`` in order, comments included (for ``fmt``).

    The contextual lexer decides what each word is, so this follows the
    parser rather than re-lexing; raises :class:`DiagnosticError` like
    :func:`parse`.
    """
    _, found, comments = _run(text, file)
    return sorted(found + comments, key=lambda t: token_offsets(t)[0])


def _run(text: str, file: str, max_tokens: int = MAX_TOKENS) -> tuple[lark.Tree, list[Token], list[Token]]:
    """Parse step by step: (lark tree, tokens, comments)."""
    with collecting_comments(max_tokens) as comments:
        interactive = lark_parser().parse_interactive(text)
        found: list[Token] = []
        try:
            for token in interactive.iter_parse():
                if _glued(token, text):
                    raise DiagnosticError(_glued_word(token, text, file, interactive))
                if token.type in _NUMBERS:
                    _check_digits(token, file)
                found.append(token)
                if len(found) + len(comments.comments) > max_tokens:
                    raise TooManyTokens(token)
                comments.limit = max_tokens - len(found)  # what comments may still take
            raw = interactive.feed_eof(found[-1] if found else None)
        except UnexpectedInput as exc:
            comments.limit = None  # the diagnostic replays the parse up to the error
            raise DiagnosticError(syntax_diagnostic(exc, text, file, found)) from None
        except TooManyTokens as exc:
            raise DiagnosticError(_too_many(exc.token, file)) from None
    return raw, found, list(comments.comments)


def _check_digits(token: Token, file: str) -> None:
    """E006 for a number of more than :data:`MAX_DIGITS` digits (in a number,
    a grid's ``7x10`` or a transition's parts)."""
    word = str(token)
    if token.type == "TRANSITION":
        runs = [m for m in _WORDS.finditer(word) if m.group().isdigit()]
    else:
        runs = list(_DIGITS.finditer(word))
    long = next((m for m in runs if m.end() - m.start() > MAX_DIGITS), None)
    if long is None:
        return
    at = token_span(file, token)
    col = at.col + long.start() if at.line == at.end_line else at.col
    digits = long.end() - long.start()
    raise DiagnosticError(
        Diagnostic(
            "E006",
            f"a number of {digits:,} digits: numbers have at most {MAX_DIGITS} digits",
            Span(file, at.line, col, at.line, col + digits),
            "cells, robots, events and steps are below 1,000,000,000",
        )
    )


def _too_many(token: Token, file: str) -> Diagnostic:
    at = token_span(file, token)
    return Diagnostic(
        "E007",
        f"more than {MAX_TOKENS:,} words, numbers and comments: a spec and its includes hold at most that many",
        at,
        "write long lists as ranges (`12..40`) and name them once with `const`",
    )


_DIGITS = re.compile(r"[0-9]+")
_WORDS = re.compile(r"[A-Za-z0-9_]+")


def _glued(token: Token, text: str) -> bool:
    """A keyword that is only the front of a longer word (``robott``)."""
    word = str(token)
    if not (word[:1].isalpha() and token.type not in ("NAME", "TRANSITION", "DIMENSIONS", "STRING")):
        return False
    _, end = token_offsets(token)
    return end < len(text) and (text[end].isalnum() or text[end] == "_")


def _glued_word(token: Token, text: str, file: str, interactive: InteractiveParser) -> Diagnostic:
    start, end = token_offsets(token)
    while end < len(text) and (text[end].isalnum() or text[end] == "_"):
        end += 1
    word = text[start:end]
    at = token_span(file, token)
    span = Span(file, at.line, at.col, at.line, at.col + len(word))
    expected = interactive.accepts()
    hint = did_you_mean(word, _keywords(expected)) or f"did you mean `{token}`?"
    return Diagnostic("E005", f"unknown word `{word}`: expected {_expected(expected)}", span, hint)


def syntax_diagnostic(exc: UnexpectedInput, text: str, file: str, found: list[Token] | None = None) -> Diagnostic:
    """The user-facing diagnostic for a lark syntax error (``found``: the
    tokens before it, to tell a block left open)."""
    if isinstance(exc, UnexpectedCharacters):
        return _bad_character(exc, text, file)
    assert isinstance(exc, UnexpectedToken)
    token = exc.token
    names = _acceptable(text, token_offsets(token)[0] if token.type != "$END" else None) or exc.expected
    unclosed = _unclosed(found or [], token, names, text, file)
    if unclosed is not None:
        return unclosed
    expected = _expected(names)
    mistake = _mistake(exc)
    if token.type == "$END":
        span = _end_span(text, file)
        return Diagnostic(
            "E003", f"the file ends too early: expected {expected}", span, mistake[1] if mistake else None
        )
    span = token_span(file, token)
    if mistake:
        return Diagnostic("E001", f"{mistake[0]} (found {_describe(token)})", span, mistake[1])
    hint = NOT_NEEDED.get(str(token))
    if token.type == "NAME":
        hint = did_you_mean(str(token), _keywords(names))
    return Diagnostic("E001", f"unexpected {_describe(token)}: expected {expected}", span, hint)


def _unclosed(found: list[Token], token: Token, names: Iterable[str], text: str, file: str) -> Diagnostic | None:
    """A new statement (or the end of the file) where a `}` would close a
    block still open: the error names the block and points at both places."""
    if "RBRACE" not in names or not (token.type == "$END" or _fits_after_brace(text, token)):
        return None
    opened = _open_block(found)
    if opened is None:
        return None
    brace, what = opened
    note = ((_opener_span(found, brace, file), "the block opened here is not closed"),)
    if token.type == "$END":
        return Diagnostic(
            "E003",
            f"the file ends inside the `{what}` block: it is not closed",
            _end_span(text, file),
            f"add `}}` at the end to close the `{what}` block",
            notes=note,
        )
    at = token_span(file, token)
    return Diagnostic(
        "E001",
        f"unexpected `{token}`: the `{what}` block before it is not closed",
        at,
        f"add `}}` to close the `{what}` block before line {at.line}",
        notes=note,
    )


def _fits_after_brace(text: str, token: Token) -> bool:
    """Whether ``token`` would be accepted had a `}` come before it: the
    parse replayed up to it, a `}` fed in, and the parser asked."""
    interactive = lark_parser().parse_interactive(text)
    pos = token_offsets(token)[0]
    try:
        for tok in interactive.iter_parse():
            if token_offsets(tok)[0] >= pos:
                break
    except UnexpectedInput:  # the lexer refused the token: the parse stands just before it
        pass
    try:
        interactive.feed_token(Token("RBRACE", "}"))
        return token.type in interactive.accepts()
    except UnexpectedInput:
        return False


def _open_block(found: list[Token]) -> tuple[int, str] | None:
    """The index of the innermost `{` of ``found`` left open, and its opener
    in words (``robot 1``, ``warehouse``, ``automaton A``)."""
    stack: list[int] = []
    for k, tok in enumerate(found):
        if tok.type == "LBRACE":
            stack.append(k)
        elif tok.type == "RBRACE" and stack:
            stack.pop()
    if not stack:
        return None
    k = stack[-1]
    start = _opener_start(found, k)
    return k, " ".join(str(t) for t in found[start:k])


def _opener_start(found: list[Token], brace: int) -> int:
    """Where the words that open the block at ``brace`` begin: its keyword
    (at most three words back), else the word just before it."""
    for j in range(brace - 1, max(brace - 4, -1), -1):
        if _keyword(found[j].type) is not None:
            return j
    return max(brace - 1, 0)


def _opener_span(found: list[Token], brace: int, file: str) -> Span:
    """From the block's first word to its `{` when they share a line, else the `{`."""
    first, last = token_span(file, found[_opener_start(found, brace)]), token_span(file, found[brace])
    if first.line != last.line:
        return last
    return Span(file, first.line, first.col, last.end_line, last.end_col)


def _bad_character(exc: UnexpectedCharacters, text: str, file: str) -> Diagnostic:
    pos = _lexer_position(exc)
    char = text[pos] if pos < len(text) else ""
    span = Span(file, exc.line, exc.column, exc.line, exc.column + 1)
    if char == '"':
        return Diagnostic("E004", "this string is not closed before the end of the line", span, 'add the closing `"`')
    shown = repr(char)[1:-1] if not char.isprintable() or char == "`" else char
    expected = _expected(_acceptable(text, pos) or exc.allowed or set())
    hint = "numbers are whole numbers; a range is written `32..35`" if char in ".-" else NOT_NEEDED.get(char)
    return Diagnostic("E002", f"unexpected character `{shown}`: expected {expected}", span, hint)


def _lexer_position(exc: UnexpectedCharacters) -> int:
    """The offset of the character the lexer stopped at.

    lark declares ``pos_in_stream = None`` on the base class; the lexer's
    error always sets it.
    """
    pos: object = exc.pos_in_stream
    assert isinstance(pos, int), "UnexpectedCharacters without a position"
    return pos


def _acceptable(text: str, pos: int | None) -> set[str]:
    """The terminals the parser accepts just before ``pos`` (None: the end).

    LALR's merged states expect more than is really possible; replaying the
    parse up to the error and asking the parser gives the exact set.
    """
    interactive = lark_parser().parse_interactive(text)
    try:
        for token in interactive.iter_parse():
            if pos is not None and token_offsets(token)[0] >= pos:
                break
    except UnexpectedInput:
        pass
    try:
        return set(interactive.accepts())
    except UnexpectedInput:  # pragma: no cover - a state that accepts nothing
        return set()


def _end_span(text: str, file: str) -> Span:
    lines = text.splitlines() or [""]
    line = len(lines)
    col = len(lines[-1].expandtabs(1)) + 1
    return Span(file, line, col, line, col)


def _describe(token: Token) -> str:
    if token.type == "INT":
        return f"number {token}"
    if token.type in ("NAME", "FLOAT", "STRING", "TRANSITION", "DIMENSIONS"):
        return f"`{token}`"
    return f"`{token}`" if str(token) else FRIENDLY.get(token.type, token.type)


def _keyword(name: str) -> str | None:
    term = _terminals().get(name)
    if term is not None and term.pattern.type == "str":
        return term.pattern.value
    return None


def _keywords(names: Iterable[str]) -> list[str]:
    return [k for k in (_keyword(n) for n in names) if k and k.isalpha()]


def _terminals() -> dict:
    return {t.name: t for t in lark_parser().terminals}


def _expected(names: Iterable[str]) -> str:
    words = set()
    starters = set()
    for name in names:
        keyword = _keyword(name)
        if keyword in STATEMENT_KEYWORDS:
            starters.add(keyword)
        elif keyword is not None:
            words.add(f"`{keyword}`")
        elif name in FRIENDLY:
            words.add(FRIENDLY[name])
    # All statement keywords acceptable means "a statement may begin here".
    if len(starters) >= len(STATEMENT_KEYWORDS) - 1:
        words.add("a new statement")
        words.discard(FRIENDLY["$END"])
    else:
        words.update(f"`{k}`" for k in starters)
    ordered = sorted(words, key=lambda w: (w.startswith("`"), w))
    if not ordered:
        return "something else"
    if len(ordered) > 12:
        ordered = ordered[:12] + ["..."]
    return ordered[0] if len(ordered) == 1 else ", ".join(ordered[:-1]) + " or " + ordered[-1]


def _mistake(exc: UnexpectedToken) -> tuple[str, str | None] | None:
    if exc.state is None:
        return None
    try:
        return exc.match_examples(lark_parser().parse, MISTAKES, use_accepts=False)
    except Exception:  # noqa: BLE001 - a failed guess must not hide the error
        return None
