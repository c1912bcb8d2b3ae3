"""Plain automata (``automaton NAME { ... }``) and compositions (``plant P = sync(...)``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from ..diagnostics import Span, did_you_mean
from ..syntax.nodes import (
    AutomatonStmt,
    Call,
    CompositionStmt,
    EventList,
    EventNode,
    EventsBlock,
    InitialItem,
    MarkedItem,
    Range,
    State,
    StatesItem,
    Transition,
    Word,
)
from .model import AutomatonDecl, Composition, EventDecl
from .options import ROLES, spelled
from .report import Report
from .values import MAX_RANGE, list_span, reserve

# op -> argument kinds: "a" an automaton, "a+" one or more, "e" a list of events,
# "e?" an optional last list of events.
OPS: dict[str, tuple[str, ...]] = {
    "sync": ("a+",),
    "meet": ("a+",),
    "supcon": ("a", "a"),
    "trim": ("a",),
    "selfloop": ("a", "e"),
    "allevents": ("a",),
    "project": ("a", "e"),
    "minstate": ("a",),
    "complement": ("a", "e?"),
    "supnorm": ("a", "a", "e"),
    "supreduce": ("a", "a"),
    "natobs": ("a", "e"),
}
SIGNATURES = {
    "sync": "sync(A, B, ...)",
    "meet": "meet(A, B, ...)",
    "supcon": "supcon(PLANT, SPEC)",
    "trim": "trim(A)",
    "selfloop": "selfloop(A, [EVENTS])",
    "allevents": "allevents(A)",
    "project": "project(A, [NULL EVENTS])",
    "minstate": "minstate(A)",
    "complement": "complement(A) or complement(A, [EXTRA EVENTS])",
    "supnorm": "supnorm(SPEC, PLANT, [NULL EVENTS])",
    "supreduce": "supreduce(PLANT, SUPERVISOR)",
    "natobs": "natobs(A, [IMAGE EVENTS])",
}


@dataclass
class Alphabet:
    """Event names and controllability across the whole file."""

    report: Report
    by_label: dict[int, tuple[str | None, bool, Span]] = field(default_factory=dict)
    by_name: dict[str, tuple[int, Span]] = field(default_factory=dict)

    def declare(self, e: EventNode) -> EventDecl:
        controllable = e.control.text == "controllable" if e.control is not None else e.label % 2 == 1
        name = e.name.text if e.name is not None else None
        if e.name is not None and name is not None:
            other = self.by_name.get(name)
            if other is not None and other[0] != e.label:
                self.report.error(
                    "E607",
                    f"event name `{name}` is {other[0]} elsewhere, here {e.label}",
                    e.name.span,
                    "one name, one number",
                    notes=((other[1], "named here"),),
                )
            self.by_name.setdefault(name, (e.label, e.name.span))
        known = self.by_label.get(e.label)
        if known is not None:
            if name is not None and known[0] is not None and known[0] != name:
                self.report.error(
                    "E607",
                    f"event {e.label} is `{known[0]}` elsewhere, here `{name}`",
                    e.name.span if e.name else e.span,
                    notes=((known[2], "named here"),),
                )
            if known[1] != controllable:
                self.report.error(
                    "E608",
                    f"event {e.label} is {_ctrl(known[1])} elsewhere, here {_ctrl(controllable)}",
                    e.span,
                    notes=((known[2], "declared here"),),
                )
            if name is None:
                name = known[0]
        else:
            if controllable != (e.label % 2 == 1):
                self.report.warning(
                    "W005",
                    f"event {e.label} is {_ctrl(controllable)}, against TCT's rule (odd controllable, even not)",
                    e.span,
                    "ADS export will renumber it to keep TCT's parity",
                )
        if known is None or (known[0] is None and name is not None):
            self.by_label[e.label] = (name, controllable, e.span)
        return EventDecl(e.label, name, controllable)

    def label(self, word: Word, allowed: dict[int, EventDecl] | None = None) -> int | None:
        """The label of an event written as a number or a name."""
        if word.text.isdigit():
            label = int(word.text)
        elif word.text in self.by_name:
            label = self.by_name[word.text][0]
        else:

            def names() -> list[str]:
                return [n for n, (l, _) in self.by_name.items() if allowed is None or l in allowed]

            self.report.error(
                "E602",
                f"unknown event `{word.text}`",
                word.span,
                self.report.suggest(word.text, names) or "declare it in an automaton's `events { ... }`",
            )
            return None
        if allowed is not None and label not in allowed:
            shown = ", ".join(str(l) for l in sorted(allowed)) or "none"
            self.report.error(
                "E602",
                f"event {word.text} is not one of this automaton's events ({shown})",
                word.span,
                "add it to `events { ... }`",
            )
            return None
        return label


def _ctrl(c: bool) -> str:
    return "controllable" if c else "uncontrollable"


def automaton(statement: AutomatonStmt, alphabet: Alphabet) -> AutomatonDecl | None:
    """An ``automaton NAME { events ... states ... initial ... marked ... a -e-> b }``."""
    name = statement.name
    block = statement  # its items: events, states, initial, marked, transitions
    report = alphabet.report
    events = _events(block, alphabet)
    states = _states(block, report)
    if not states:
        report.error("E609", f"automaton {name.text} has no states", name.span, "add `states NAME ...`")
        return None
    initial = _initial(name, block, states, report)
    marked: list[str] = []
    for item in (i for i in block.items if isinstance(i, MarkedItem)):
        marked += [s for s in _refs(item.states, states, report) if s not in marked]
    if not any(isinstance(i, MarkedItem) for i in block.items):
        report.warning(
            "W003",
            f"automaton {name.text} has no marker states",
            name.span,
            "add `marked STATE ...` (TCT needs marker states for nonblocking)",
        )
    transitions = _transitions(block, states, events, alphabet)
    if initial is None:
        return None
    order = [initial] + [s for s in states if s != initial]
    return AutomatonDecl(
        name.text, tuple(events.values()), tuple(order), initial, tuple(marked), tuple(transitions), statement.span
    )


def _events(block: AutomatonStmt, alphabet: Alphabet) -> dict[int, EventDecl]:
    events: dict[int, EventDecl] = {}
    where: dict[int, Span] = {}
    for b in (i for i in block.items if isinstance(i, EventsBlock)):
        for e in b.items:
            if e.label in events:
                alphabet.report.error(
                    "E604",
                    f"event {e.label} is declared twice",
                    e.label_span,
                    notes=((where[e.label], "first declared here"),),
                )
                continue
            events[e.label] = alphabet.declare(e)
            where[e.label] = e.span
    return events


def _states(block: AutomatonStmt, report: Report) -> dict[str, Span]:
    states: dict[str, Span] = {}
    for item in (i for i in block.items if isinstance(i, StatesItem)):
        for word in _expand(item.states, report):
            if word.text in states:
                report.error(
                    "E603",
                    f"state `{word.text}` is declared twice",
                    word.span,
                    notes=((states[word.text], "first declared here"),),
                )
            else:
                states[word.text] = word.span
    return states


def _expand(args: Sequence[State], report: Report) -> list[Word]:
    out: list[Word] = []
    size = sum(
        a.hi.literal - a.lo.literal + 1
        if isinstance(a, Range) and 0 <= a.hi.literal - a.lo.literal < MAX_RANGE
        else not isinstance(a, Range)
        for a in args
    )
    if args and not reserve(report, size, list_span(args)):
        return out
    for a in args:
        if not isinstance(a, Range):
            out.append(a)
        elif a.lo.literal > a.hi.literal:
            report.error(
                "E108",
                f"the range {a.lo.literal}..{a.hi.literal} is empty",
                a.span,
                f"write it low to high: `{a.hi.literal}..{a.lo.literal}`",
            )
        elif a.hi.literal - a.lo.literal >= MAX_RANGE:
            report.error("E113", f"the range {a.lo.literal}..{a.hi.literal} is too large", a.span)
        else:
            out += [Word(text=str(v), span=a.span) for v in range(a.lo.literal, a.hi.literal + 1)]
    return out


def _refs(args: Sequence[State], states: dict[str, Span], report: Report) -> list[str]:
    out = []
    for word in _expand(args, report):
        if _known_state(word, states, report):
            out.append(word.text)
    return out


def _known_state(word: Word, states: dict[str, Span], report: Report) -> bool:
    if word.text in states:
        return True
    report.error(
        "E601",
        f"unknown state `{word.text}`",
        word.span,
        report.suggest(word.text, states) or "declare it in `states ...`",
    )
    return False


def _initial(name: Word, block: AutomatonStmt, states: dict[str, Span], report: Report) -> str | None:
    items = [i for i in block.items if isinstance(i, InitialItem)]
    if not items:
        report.error(
            "E605", f"automaton {name.text} has no initial state", name.span, f"add `initial {next(iter(states))}`"
        )
        return None
    if len(items) > 1:
        report.error(
            "E605",
            f"automaton {name.text} has more than one initial state",
            items[1].span,
            notes=((items[0].span, "first given here"),),
        )
    word = items[0].states[0]
    if isinstance(word, Range):
        report.error("E605", "the initial state is one state, not a range", word.span)
        return None
    return word.text if _known_state(word, states, report) else None


def _transitions(
    block: AutomatonStmt, states: dict[str, Span], events: dict[int, EventDecl], alphabet: Alphabet
) -> list[tuple[str, int, str]]:
    out: list[tuple[str, int, str]] = []
    seen: dict[tuple[str, int], tuple[str, Span]] = {}
    for t in (i for i in block.items if isinstance(i, Transition)):
        ok = _known_state(t.source, states, alphabet.report) & _known_state(t.target, states, alphabet.report)
        label = alphabet.label(t.event, events)
        if not ok or label is None:
            continue
        key = (t.source.text, label)
        if key in seen and seen[key][0] != t.target.text:
            alphabet.report.error(
                "E606",
                f"state `{t.source.text}` has event {t.event.text} to both `{seen[key][0]}` and `{t.target.text}`",
                t.span,
                "automata are deterministic: one target per state and event",
                notes=((seen[key][1], "first transition"),),
            )
            continue
        if key not in seen:
            seen[key] = (t.target.text, t.span)
            out.append((t.source.text, label, t.target.text))
    return out


def composition(
    statement: CompositionStmt, defined: dict[str, Span], later: dict[str, Span], alphabet: Alphabet
) -> Composition | None:
    """``plant|spec|supervisor|automaton NAME = op(args)``."""
    report = alphabet.report
    call = statement.call
    op = call.op.text
    if op not in OPS:
        report.error(
            "E702", f"unknown operation `{op}`", call.op.span, did_you_mean(op, OPS) or "operations: " + ", ".join(OPS)
        )
        return None
    args = _arguments(op, call, defined, later, alphabet)
    if args is None:
        return None
    role = spelled(statement.role.text, ROLES, statement.role.span)
    return Composition(role, statement.name.text, op, tuple(args), statement.span)


def _arguments(
    op: str, call: Call, defined: dict[str, Span], later: dict[str, Span], alphabet: Alphabet
) -> list[str | tuple[int, ...]] | None:
    report = alphabet.report
    kinds = OPS[op]
    if kinds[-1] == "e?":
        kinds = kinds if len(call.args) == len(kinds) else kinds[:-1]
        kinds = tuple(k.rstrip("?") for k in kinds)
    wrong = len(call.args) != len(kinds) if kinds[-1] != "a+" else not call.args
    if not wrong:
        wanted = [kinds[min(i, len(kinds) - 1)] for i in range(len(call.args))]
        wrong = any((k == "e") != isinstance(a, EventList) for k, a in zip(wanted, call.args))
    if wrong:
        report.error(
            "E703",
            f"`{op}` takes {SIGNATURES[op]}",
            call.span,
            f"it was given {_given(call.args)}; an automaton is named (`MACH1`), "
            "a list of events is bracketed (`[11, 13]`)",
        )
        return None
    out: list[str | tuple[int, ...]] = []
    failed = False
    for a in call.args:
        found = _event_list(a, alphabet) if isinstance(a, EventList) else _automaton_ref(a, defined, later, report)
        if found is None:
            failed = True
        else:
            out.append(found)
    return None if failed else out


def _given(args: Sequence[object]) -> str:
    """What a call was given, in words: ``2 automata and 1 event list``."""
    lists = sum(isinstance(a, EventList) for a in args)
    names = len(args) - lists
    parts = [f"{names} automat{'on' if names == 1 else 'a'}"] if names else []
    parts += [f"{lists} event list{'s' if lists != 1 else ''}"] if lists else []
    return " and ".join(parts) or "nothing"


def _automaton_ref(word: Word, defined: dict[str, Span], later: dict[str, Span], report: Report) -> str | None:
    if word.text in defined:
        return word.text
    if word.text in later:
        report.error(
            "E114",
            f"`{word.text}` is used before it is defined",
            word.span,
            "move its definition above this line",
            notes=((later[word.text], "defined here"),),
        )
    else:
        report.error(
            "E701",
            f"unknown automaton `{word.text}`",
            word.span,
            report.suggest(word.text, defined) or "define it with `automaton NAME { ... }`",
        )
    return None


def _event_list(events: EventList, alphabet: Alphabet) -> tuple[int, ...] | None:
    labels: list[int] = []
    ok = True
    for item in events.events:
        if isinstance(item, Range):
            words = _expand([item], alphabet.report)
            ok &= bool(words)
            labels += [int(w.text) for w in words]
            continue
        label = alphabet.label(item)
        ok &= label is not None
        if label is not None:
            labels.append(label)
    return tuple(sorted(set(labels))) if ok else None
