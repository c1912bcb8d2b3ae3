"""Reading libFAUDES ``.gen`` files (token format or XML) as automata.

Events get TCT labels: a name with a number suffix, as :func:`write_gen`
writes them (``start1_11``, ``e11``), keeps that number (and the name before
it); the other names are numbered in file order, controllable ones (``+C+``,
``<Controllable/>``) with the free odd numbers from 1, the others with the
free even numbers from 2 (TCT's parity).  States are numbered in the order
the ``<States>`` section lists them; a state's symbolic name becomes its
label.  A file with no initial state is the empty automaton.

A file with two initial states, or a state with two transitions on one
event, is nondeterministic and refused (E923), as is everything malformed
(E921-E925), with its position.  Reads are bounded (:mod:`.reading`).

>>> g = parse_gen('<Generator name="M"> <Alphabet> go +C+ done </Alphabet>'
...               '<States> idle busy </States> <TransRel> idle go busy busy done idle </TransRel>'
...               '<InitStates> idle </InitStates> <MarkedStates> idle </MarkedStates> </Generator>')
>>> g.name, sorted((l, str(e)) for l, e in g.events.items()), list(g.transitions())
('M', [(1, 'go'), (2, 'done')], [(0, 1, 1), (1, 2, 0)])
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Callable, NamedTuple, Sequence

from ..automata import Automaton, Event
from ..diagnostics import Diagnostic, DiagnosticError, Span
from .gen import event_from_gen_name
from .reading import read_text
from .tokens import Positions, Token, tokenize

MAX_GEN_STATES = 2_000_000
_ROOTS = ("Generator", "System")
_FLAGS = re.compile(r"^\+[A-Za-z]*\+$")
_DECIMAL = re.compile(r"^(0|[1-9][0-9]*)$")
_INDEXED = re.compile(r"^(?P<name>.+)#(?P<index>0|[1-9][0-9]*)$")

# The tokens of one element's body, each with its nesting depth below the element.
Body = Sequence[tuple[Token, int]]


class _Event(NamedTuple):
    name: str
    controllable: bool
    token: Token


class _Failure(Exception):
    """A malformed file: reading stops at the first structural error."""


def read_gen(path: str | Path) -> Automaton:
    """Read a libFAUDES ``.gen`` file (at most 16 MiB, a regular file); a
    missing or unreadable file is E901, bad content E921-E925."""
    text = read_text(path, hint="check the file name (libFAUDES files end in .gen)")
    return parse_gen(text, str(path))


def parse_gen(text: str, filename: str = "<gen>") -> Automaton:
    """An automaton from ``.gen`` text; :class:`DiagnosticError` with every
    problem found (reading stops at the first malformed token)."""
    reader = _GenReader(filename, Positions(text))
    try:
        reader.read(tokenize(text, filename))
        g = reader.automaton(Path(filename).stem)
    except _Failure:
        g = None
    if reader.errors or g is None:
        raise DiagnosticError(reader.errors)
    return g


class _GenReader:
    def __init__(self, filename: str, positions: Positions):
        self.file = filename
        self.positions = positions
        self.errors: list[Diagnostic] = []
        self.name: str | None = None
        self.events: dict[str, _Event] = {}
        self.states: list[tuple[int, str | None, Token]] = []  # (libFAUDES index, symbolic name, declaring token)
        self.by_index: dict[int, int] = {}
        self.by_name: dict[str, int] = {}
        self.transitions: list[tuple[Token, Token, Token]] = []
        self.initial: list[Token] = []
        self.marked: list[Token] = []

    def error(
        self, code: str, message: str, token: Token, hint: str | None = None, notes: Sequence[tuple[Span, str]] = ()
    ) -> None:
        self.errors.append(Diagnostic(code, message, self.span(token), hint, notes=tuple(notes)))

    def span(self, token: Token) -> Span:
        return self.positions.span(self.file, token)

    def fail(self, message: str, token: Token, hint: str) -> _Failure:
        self.error("E921", message, token, hint)
        return _Failure()

    # -- structure ------------------------------------------------------------

    def read(self, tokens: list[Token]) -> None:
        if not tokens or tokens[0].kind != "begin" or tokens[0].text not in _ROOTS:
            at = tokens[0] if tokens else Token("word", "", 0)
            raise self.fail("not a libFAUDES generator", at, "a .gen file starts with `<Generator>`")
        root = tokens[0]
        self.name = root.attrs.get("name") if root.attrs else None
        i = 1
        while i < len(tokens):
            tok = tokens[i]
            if tok.kind == "end" and tok.text == root.text:
                return
            if tok.kind == "begin":
                body, i = self.body(tokens, i)
                self.section(tok, body)
                continue
            if tok.kind in ("word", "string") and i == 1 and self.name is None:
                self.name = tok.text  # the older layout: `<Generator> "name"`
            else:
                raise self.fail(
                    f"unexpected `{tok.text}` in the generator",
                    tok,
                    "everything in a generator sits in a section such as `<States> ... </States>`",
                )
            i += 1
        raise self.fail(f"no `</{root.text}>` at the end", tokens[-1], f"close the file with `</{root.text}>`")

    def body(self, tokens: list[Token], i: int) -> tuple[list[tuple[Token, int]], int]:
        """The tokens inside the tag at ``i`` with their depth (0 = directly
        inside), and the index after its end tag."""
        open_tag, depth = tokens[i], 0
        body: list[tuple[Token, int]] = []
        for j in range(i + 1, len(tokens)):
            tok = tokens[j]
            if tok.kind == "end":
                if depth == 0:
                    if tok.text != open_tag.text:
                        raise self.fail(
                            f"`</{tok.text}>` closes `<{open_tag.text}>`",
                            tok,
                            f"close `<{open_tag.text}>` (line {self.positions.line_col(open_tag.offset)[0]}) first",
                        )
                    return body, j + 1
                depth -= 1
                body.append((tok, depth))
                continue
            body.append((tok, depth))
            depth += tok.kind == "begin"
        raise self.fail(f"`<{open_tag.text}>` is never closed", open_tag, f"add `</{open_tag.text}>`")

    def section(self, tag: Token, body: list[tuple[Token, int]]) -> None:
        handler = {
            "Alphabet": self.alphabet,
            "States": self.state_set,
            "StateSet": self.state_set,
            "TransRel": self.transition_relation,
            "TransitionRelation": self.transition_relation,
            "InitStates": lambda b: self.initial.extend(self.references(b)),
            "MarkedStates": lambda b: self.marked.extend(self.references(b)),
        }.get(tag.text)
        if handler is not None:
            handler(body)  # other sections (attributes, state names of other tools) are skipped

    # -- sections -------------------------------------------------------------

    def alphabet(self, body: Body) -> None:
        last: str | None = None
        for tok, depth in body:
            if tok.kind == "begin" and tok.text == "Event" and depth == 0:
                last = self.event(tok, (tok.attrs or {}).get("name"), False)
            elif tok.kind == "begin" and tok.text == "Controllable" and depth == 1 and last is not None:
                self.events[last] = self.events[last]._replace(controllable=True)
            elif depth == 0 and tok.kind == "word" and _FLAGS.match(tok.text):
                if last is not None:
                    self.events[last] = self.events[last]._replace(controllable="C" in tok.text)
            elif depth == 0 and tok.kind in ("word", "string"):
                last = self.event(tok, tok.text, False)

    def event(self, tok: Token, name: str | None, controllable: bool) -> str | None:
        if not name:
            self.error("E921", "an event without a name", tok, 'write `<Event name="alpha"/>`')
            return None
        if name in self.events:
            first = self.events[name].token
            self.error("E922", f"event `{name}` is listed twice", tok, notes=((self.span(first), "first listed here"),))
            return None
        self.events[name] = _Event(name, controllable, tok)
        return name

    def state_set(self, body: Body) -> None:
        i = 0
        while i < len(body):
            tok, depth = body[i]
            if tok.kind == "begin" and tok.text == "Consecutive" and depth == 0:
                i = self.consecutive(body, i, self.declare_index)
                continue
            if tok.kind == "begin" and tok.text == "State" and depth == 0:
                self.xml_state(tok, body, i)
            elif depth == 0 and tok.kind in ("word", "string"):
                self.declare(tok)
            i += 1

    def xml_state(self, tok: Token, body: Body, i: int) -> None:
        attrs = tok.attrs or {}
        ident = attrs.get("id", "")
        if not _DECIMAL.match(ident):
            self.error("E921", f"state id `{ident}` is not a number", tok, 'write `<State id="1"/>`')
            return
        self.add_state(int(ident), attrs.get("name") or None, tok)
        for inner, depth in body[i + 1 :]:
            if inner.kind == "end" and depth == 0:
                break
            ref = Token("word", ident, inner.offset)
            if inner.kind == "begin" and inner.text == "Initial":
                self.initial.append(ref)
            elif inner.kind == "begin" and inner.text == "Marked":
                self.marked.append(ref)

    def declare(self, tok: Token) -> None:
        m = _INDEXED.match(tok.text) if tok.kind == "word" else None
        if m:
            self.add_state(int(m.group("index")), m.group("name"), tok)
        elif tok.kind == "word" and _DECIMAL.match(tok.text):
            self.add_state(int(tok.text), None, tok)
        else:
            self.add_state(max(self.by_index, default=0) + 1, tok.text, tok)

    def declare_index(self, index: int, tok: Token) -> None:
        self.add_state(index, None, tok)

    def add_state(self, index: int, name: str | None, tok: Token) -> None:
        known = self.by_index.get(index, self.by_name.get(name) if name is not None else None)
        if known is not None:
            self.error(
                "E922",
                f"state `{tok.text}` is listed twice",
                tok,
                notes=((self.span(self.states[known][2]), "first listed here"),),
            )
            return
        if len(self.states) >= MAX_GEN_STATES:
            self.error("E925", f"more than {MAX_GEN_STATES:,} states", tok, "split the model")
            raise _Failure()
        self.by_index[index] = len(self.states)
        if name is not None:
            self.by_name[name] = len(self.states)
        self.states.append((index, name, tok))

    def consecutive(self, body: Body, i: int, each: Callable[[int, Token], None]) -> int:
        """``<Consecutive> first last </Consecutive>``: ``each(index, token)``
        for every index; returns the position after the end tag."""
        tok = body[i][0]
        inner = body[i + 1 : i + 4]
        bounds = [t for t, _ in inner[:2] if t.kind == "word" and _DECIMAL.match(t.text)]
        if len(bounds) != 2 or len(inner) < 3 or inner[2][0].kind != "end":
            raise self.fail("`<Consecutive>` takes two state numbers", tok, "write `<Consecutive> 1 10 </Consecutive>`")
        first, last = int(bounds[0].text), int(bounds[1].text)
        if last - first >= MAX_GEN_STATES:
            self.error("E925", f"more than {MAX_GEN_STATES:,} states", bounds[1], "split the model")
            raise _Failure()
        for index in range(first, last + 1):
            each(index, bounds[0])
        return i + 4

    def references(self, body: Body) -> list[Token]:
        found: list[Token] = []
        i = 0
        while i < len(body):
            tok, depth = body[i]
            if tok.kind == "begin" and tok.text == "Consecutive" and depth == 0:
                i = self.consecutive(body, i, lambda index, t: found.append(Token("word", str(index), t.offset)))
                continue
            if depth == 0 and tok.kind in ("word", "string"):
                found.append(tok)
            i += 1
        return found

    def transition_relation(self, body: Body) -> None:
        words = [t for t, depth in body if depth == 0 and t.kind in ("word", "string") and not _FLAGS.match(t.text)]
        for tok, depth in body:
            if tok.kind == "begin" and tok.text == "Transition" and depth == 0:
                a = tok.attrs or {}
                words += [Token("word", a.get(k, ""), tok.offset) for k in ("x1", "event", "x2")]
        if len(words) % 3:
            raise self.fail(
                "a transition is `source event target`",
                words[-1],
                "write one `source event target` triple per transition",
            )
        self.transitions += [(words[k], words[k + 1], words[k + 2]) for k in range(0, len(words), 3)]

    # -- the automaton --------------------------------------------------------

    def state(self, ref: Token) -> int | None:
        if ref.kind == "word" and _DECIMAL.match(ref.text) and int(ref.text) in self.by_index:
            return self.by_index[int(ref.text)]
        if ref.text in self.by_name:
            return self.by_name[ref.text]
        self.error("E922", f"unknown state `{ref.text}`", ref, "list it in `<States>`")
        return None

    def labels(self) -> dict[str, Event]:
        """Every event with its TCT label (see the module docstring)."""
        out: dict[str, Event] = {}
        owner: dict[int, _Event] = {}
        for ev in self.events.values():
            numbered = event_from_gen_name(ev.name)
            if numbered is None:
                continue
            label, name = numbered
            if label in owner:
                self.error(
                    "E924",
                    f"events `{owner[label].name}` and `{ev.name}` both have number {label}",
                    ev.token,
                    "rename one of them (the number after the last `_` is the TCT label)",
                    notes=((self.span(owner[label].token), "the other one"),),
                )
                continue
            owner[label] = ev
            out[ev.name] = Event(label, ev.controllable, name)
        free = {True: 1, False: 2}
        for ev in self.events.values():
            if ev.name not in out and event_from_gen_name(ev.name) is None:
                while free[ev.controllable] in owner:
                    free[ev.controllable] += 2
                owner[free[ev.controllable]] = ev
                out[ev.name] = Event(free[ev.controllable], ev.controllable, ev.name)
        return out

    def automaton(self, stem: str) -> Automaton | None:
        events = self.labels()
        delta: list[dict[int, int]] = [{} for _ in self.states]
        where: dict[tuple[int, int], Token] = {}
        for src_tok, ev_tok, dst_tok in self.transitions:
            src, dst = self.state(src_tok), self.state(dst_tok)
            ev = events.get(ev_tok.text)
            if ev is None and ev_tok.text not in self.events:
                self.error("E922", f"unknown event `{ev_tok.text}`", ev_tok, "list it in `<Alphabet>`")
            if src is None or dst is None or ev is None:
                continue
            old = delta[src].setdefault(ev.label, dst)
            if old != dst:
                self.error(
                    "E923",
                    f"state `{src_tok.text}` has event `{ev_tok.text}` to two states",
                    src_tok,
                    "the automata here are deterministic: keep one of the two transitions",
                    notes=((self.span(where[(src, ev.label)]), "the other transition"),),
                )
            where.setdefault((src, ev.label), src_tok)
        starts = [s for s in (self.state(t) for t in self.initial) if s is not None]
        marked = [s for s in (self.state(t) for t in self.marked) if s is not None]
        if len(set(starts)) > 1:
            self.error(
                "E923",
                "more than one initial state",
                self.initial[1],
                "the automata here have one initial state (libFAUDES' Deterministic() makes one)",
            )
        alphabet = {ev.label: ev for ev in sorted(events.values())}
        if self.errors:
            return None
        name = self.name or stem
        if not starts:
            return Automaton.empty(name, alphabet)
        named = any(n is not None for _, n, _ in self.states)
        labels = [n if n is not None else index for index, n, _ in self.states] if named else None
        return Automaton(name, alphabet, delta, starts[0], marked, labels)
