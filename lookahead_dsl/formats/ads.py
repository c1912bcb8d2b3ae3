"""TCT ADS files: write them exactly as CTCT does, read them tolerantly.

An ADS file holds a name, a state count (states ``0 .. size-1``, 0 initial),
marker states, vocal states and ``source label target`` triples.  It has no
alphabet: the events are the labels used, controllable when odd.  Writing
renumbers states so that the initial one is 0 and returns the number -> label
map (:func:`write_state_map` puts it in ``NAME.json`` beside ``NAME.ADS``);
events whose controllability breaks TCT's parity get fresh labels first, with
a warning, and the event map goes in the same JSON file.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Hashable, NamedTuple, Sequence

from ..automata import Automaton, Event, parity_renumbering, relabel
from ..automata.structure import MAX_TCT_LABEL
from ..diagnostics import MAX_FILE_BYTES, Diagnostic, DiagnosticError, FileRefused, Span, read_limited
from .labels import label_from_json, label_json

HEADER = "# CTCT ADS auto-generated"
MAX_ADS_STATES = 2_000_000  # TCT's limit, as the state size block says
# A state label read back from a state map nests at most this deep (a product
# of products of ... adds one level each time); a deeper one is no map of ours.
MAX_LABEL_DEPTH = 32
SIZE_BLOCK = (
    "State size (State set will be (0,1....,size-1)):",
    "# <-- Enter state size, in range 0 to 2000000, on line below.",
)
MARKER_BLOCK = (
    "Marker states:",
    "# <-- Enter marker states, one per line.",
    "# To mark all states, enter *.",
    "# If no marker states, leave line blank.",
    "# End marker list with blank line.",
)
VOCAL_BLOCK = (
    "Vocal states:",
    "# <-- Enter vocal output states, one per line.",
    "# Format: State  Vocal_Output.  Vocal_Output in range 10 to 99.",
    "# Example: 0 10",
    "# If no vocal states, leave line blank.",
    "# End vocal list with blank line.",
)
TRANSITION_BLOCK = (
    "Transitions:",
    "# <-- Enter transition triple, one per line.",
    "# Format: Exit_(Source)_State  Transition_Label  Entrance_(Target)_State.",
    "# Transition_Label in range 0 to 9999.",
    "# Example: 2 0 1 (for transition labeled 0 from state 2 to state 1).",
)


class AdsExport(NamedTuple):
    """What :func:`write_ads` wrote: the file, the state map ``{number:
    label}``, the event map ``{written label: original label}`` (identity
    unless the parity rule forced new labels) and any warnings."""

    path: Path
    states: dict[int, Hashable]
    events: dict[int, int]
    warnings: tuple[Diagnostic, ...]


# --- writing ------------------------------------------------------------------


def tct_order(g: Automaton) -> list[int]:
    """Old state numbers in ADS order: the initial state first, then the
    others in increasing order."""
    if g.initial is None:
        return []
    return [g.initial] + [s for s in range(g.num_states) if s != g.initial]


def ads_text(g: Automaton, name: str | None = None) -> str:
    """The ADS text of ``g`` (states renumbered by :func:`tct_order`)."""
    order = tct_order(g)
    new = {old: i for i, old in enumerate(order)}
    lines = [HEADER, "", name or g.name or "UNNAMED", ""]
    lines += [*SIZE_BLOCK, str(len(order)), ""]
    lines += [*MARKER_BLOCK, *(str(m) for m in sorted(new[s] for s in g.marked if s in new)), ""]
    lines += [*VOCAL_BLOCK, ""]
    lines += list(TRANSITION_BLOCK)
    triples = sorted((new[src], label, new[dst]) for src, label, dst in g.transitions())
    lines += [f"{src:<5} {label:<3} {dst}" for src, label, dst in triples]
    return "\n".join(lines) + "\n"


def write_ads(g: Automaton, path: str | Path, name: str | None = None, state_map: bool = True) -> AdsExport:
    """Write ``g`` as TCT ADS to ``path`` (and ``NAME.json`` beside it unless
    ``state_map`` is false and no event was renumbered).

    The name in the file is ``name``, else ``g.name``, else the file's stem.
    """
    path = Path(path)
    name = name or g.name or path.stem
    try:
        mapping = parity_renumbering(g)
    except ValueError:
        raise DiagnosticError(
            Diagnostic(
                "E908",
                f"{name} cannot be written as TCT ADS: more events than TCT's labels 0..{MAX_TCT_LABEL} hold",
                None,
                "write it as .gen, .dot or JSON instead (--format gen,dot,json)",
            )
        ) from None
    warnings: tuple[Diagnostic, ...] = ()
    if mapping:
        g = relabel(g, mapping)
        moved = ", ".join(f"{old} -> {new}" for old, new in sorted(mapping.items()))
        warnings = (
            Diagnostic(
                "W901",
                f"{name}: events renumbered for TCT (odd = controllable, labels 0..{MAX_TCT_LABEL}): {moved}",
                Span(str(path), 1, 1),
                f"the event map is in {path.with_suffix('.json').name}",
                severity="warning",
            ),
        )
    path.write_text(ads_text(g, name), encoding="utf-8")
    states = {i: g.label_of(old) for i, old in enumerate(tct_order(g))}
    back = {new: old for old, new in mapping.items()}
    events = {label: back.get(label, label) for label in sorted(g.events)}
    if state_map or mapping:
        write_state_map(path.with_suffix(".json"), name, states, g, events)
    return AdsExport(path, states, events, warnings)


def write_state_map(
    path: str | Path, name: str, states: dict[int, Hashable], g: Automaton, events: dict[int, int] | None = None
) -> Path:
    """Write ``{"name", "states": {number: label}, "events": {label: {"original",
    "controllable", "name"}}}`` as JSON (keys in numeric order); ``events``
    maps written labels to original ones (identity by default)."""
    if events is None:
        events = {label: label for label in g.events}
    data = {
        "name": name,
        "states": {str(i): label_json(states[i]) for i in sorted(states)},
        "events": {
            str(label): {
                "original": events[label],
                "controllable": g.events[label].controllable,
                "name": g.events[label].name,
            }
            for label in sorted(events)
        },
    }
    path = Path(path)
    path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    return path


# --- reading ------------------------------------------------------------------

_SECTIONS = (("state size", "size"), ("marker", "marker"), ("vocal", "vocal"), ("transition", "trans"))
_NUMBER = re.compile(r"[^\s,\[\]()]+")
_DECIMAL = re.compile(r"[+-]?[0-9]+")


def _section(text: str) -> str | None:
    """The section a header line opens (``Marker states:``, ``MARKER STATES``,
    ``Transitions:`` ...), or None; a one-word line without a colon is data
    (a DES may well be called ``MARKER1``)."""
    low = text.lower()
    if ":" not in low and " " not in low:
        return None
    for prefix, key in _SECTIONS:
        if low.startswith(prefix):
            return key
    return None


def _shown(text: str, width: int = 40) -> str:
    """``text`` fit for a message: control characters escaped, long text cut.

    >>> print(_shown("a\\x1bb"), _shown("x" * 50))
    a\\x1bb xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...
    """
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    return text if len(text) <= width else text[: width - 3] + "..."


def _int(token: str) -> int:
    """An ASCII decimal number (``int`` alone would take ``1_0`` and other scripts' digits)."""
    if not _DECIMAL.fullmatch(token):
        raise ValueError(token)
    return int(token)


# A line's words with their 1-based columns.
Words = Sequence[tuple[str, int]]


def _tokens(text: str) -> list[tuple[str, int]]:
    """Tokens with their 1-based columns; commas and brackets separate."""
    return [(m.group(), m.start() + 1) for m in _NUMBER.finditer(text)]


# A plain transition line, read without the general tokenizer (most lines of a
# large file); at most 18 digits a number, so that int() stays cheap.
_TRIPLE = re.compile(r"[ \t]*([0-9]{1,18})[ \t]+([0-9]{1,18})[ \t]+([0-9]{1,18})[ \t]*")
MAX_ERRORS = 100  # reading stops after this many: a binary file must not make millions


class _TooManyErrors(Exception):
    pass


class _Reader:
    def __init__(self, text: str, filename: str):
        self.file = filename
        self.errors: list[Diagnostic] = []
        self.name: str | None = None
        self.size: int | None = None
        self.size_line = 0
        self.marks: list[tuple[int, int, int]] = []  # (state, line, col)
        self.all_marked = False
        self.triples: list[int] = []  # src, label, dst, line, four numbers a transition
        self.section: str | None = None
        self.lines = text.splitlines()
        try:
            for number, raw in enumerate(self.lines, 1):
                plain = _TRIPLE.fullmatch(raw) if self.section == "trans" else None
                if plain is not None:
                    self.triples += (int(plain[1]), int(plain[2]), int(plain[3]), number)
                else:
                    self.line(number, raw.split("#", 1)[0].rstrip(), len(raw) - len(raw.lstrip()) + 1)
        except _TooManyErrors:
            pass

    def error(self, code: str, message: str, line: int, col: int, width: int, hint: str) -> None:
        self.errors.append(Diagnostic(code, message, Span(self.file, line, col, line, col + width), hint))
        if len(self.errors) == MAX_ERRORS:
            last = self.errors[-1]
            self.errors[-1] = Diagnostic(
                last.code, last.message, last.span, f"{last.hint} (reading stopped after {MAX_ERRORS} errors)"
            )
            raise _TooManyErrors

    def columns(self, line: int) -> list[int]:
        """The columns of the numbers on ``line`` (for a diagnostic)."""
        return [col for _, col in _tokens(self.lines[line - 1].split("#", 1)[0])]

    def line(self, number: int, text: str, indent: int) -> None:
        body = text.strip()
        if not body:
            return
        key = _section(body)
        if key is not None:
            self.section = key
            return
        if self.section is None:
            if self.name is None:
                self.name = body
            else:
                self.error(
                    "E907",
                    f"unexpected text `{_shown(body)}` before the first section",
                    number,
                    indent,
                    len(body),
                    "an ADS file starts with its name, then `State size`, `Marker states`, "
                    "`Vocal states` and `Transitions`",
                )
            return
        tokens = _tokens(text)
        if tokens:  # a line of separators only (`,`, brackets) is as good as blank
            getattr(self, "read_" + self.section)(number, tokens)

    def ints(self, number: int, tokens: Words, count: int, what: str, example: str) -> list[int] | None:
        values = []
        for tok, col in tokens:
            try:
                values.append(_int(tok))
            except ValueError:
                self.error(
                    "E904", f"expected {what}, found `{_shown(tok)}`", number, col, len(tok), f"write e.g. `{example}`"
                )
                return None
        if len(values) != count:
            col = tokens[0][1]
            self.error(
                "E904",
                f"expected {what} ({count} number{'s' * (count > 1)}), found {len(values)}",
                number,
                col,
                1,
                f"write e.g. `{example}`",
            )
            return None
        return values

    def read_size(self, number: int, tokens: Words) -> None:
        if self.size is not None:
            tok, col = tokens[0]
            self.error("E902", f"a second state size `{tok}`", number, col, len(tok), "give the state size once")
            return
        values = self.ints(number, tokens, 1, "the state size", "3")
        if values is not None:
            if values[0] < 0:
                self.error(
                    "E902",
                    f"negative state size {values[0]}",
                    number,
                    tokens[0][1],
                    len(tokens[0][0]),
                    "the state size is a count, 0 or more",
                )
                return
            if values[0] > MAX_ADS_STATES:
                self.error(
                    "E902",
                    f"state size {values[0]:,} is above TCT's limit of {MAX_ADS_STATES:,}",
                    number,
                    tokens[0][1],
                    len(tokens[0][0]),
                    "an ADS file holds at most 2,000,000 states",
                )
                return
            self.size, self.size_line = values[0], number

    def read_marker(self, number: int, tokens: Words) -> None:
        for tok, col in tokens:
            if tok == "*":
                self.all_marked = True
                continue
            try:
                self.marks.append((_int(tok), number, col))
            except ValueError:
                self.error(
                    "E904",
                    f"expected a marker state, found `{_shown(tok)}`",
                    number,
                    col,
                    len(tok),
                    "list marker states one per line, or `*` to mark all states",
                )

    def read_vocal(self, number: int, tokens: Words) -> None:
        self.ints(number, tokens, 2, "a vocal state and its output", "0 10")

    def read_trans(self, number: int, tokens: Words) -> None:
        values = self.ints(number, tokens, 3, "a transition `source label target`", "0 11 1")
        if values is not None:
            self.triples += (*values, number)


def parse_ads(text: str, filename: str = "<ads>") -> Automaton:
    """An automaton from ADS text; raises :class:`DiagnosticError` (codes
    E902-E907) with every problem found."""
    r = _Reader(text, filename)
    if r.size is None and not r.errors:
        r.error(
            "E902",
            "no state size",
            max(1, len(r.lines)),
            1,
            1,
            "add `State size (State set will be (0,1....,size-1)):` and the number on the next line",
        )
    size = r.size or 0
    if r.errors:
        raise DiagnosticError(r.errors)
    delta: list[dict[int, int]] = []
    try:
        delta = _delta(r, size)
    except _TooManyErrors:
        pass
    if r.errors:
        raise DiagnosticError(r.errors)
    name = r.name or Path(filename).stem
    if size == 0:
        return Automaton.empty(name, {})
    labels = sorted({label for row in delta for label in row})
    marked = range(size) if r.all_marked else [m for m, _, _ in r.marks]
    return Automaton(name, {label: Event.tct(label) for label in labels}, delta, 0, marked)


def _delta(r: _Reader, size: int) -> list[dict[int, int]]:
    """The transitions of ``r`` as one ``label -> target`` dict a state;
    E903/E905/E906 (in ``r.errors``) for those that do not fit."""
    for state, line, col in r.marks:
        _check_state(r, state, size, line, col)
    delta: list[dict[int, int]] = [{} for _ in range(size)]
    t = r.triples
    for i in range(0, len(t), 4):
        src, label, dst, line = t[i], t[i + 1], t[i + 2], t[i + 3]
        if 0 <= src < size and 0 <= dst < size and 0 <= label <= MAX_TCT_LABEL:
            old = delta[src].setdefault(label, dst)
            if old == dst:
                continue
        cols = r.columns(line)
        if not 0 <= label <= MAX_TCT_LABEL:
            r.error(
                "E906",
                f"event label {label} out of range",
                line,
                cols[1],
                len(str(label)),
                f"TCT labels are 0 to {MAX_TCT_LABEL}",
            )
        ok_src = _check_state(r, src, size, line, cols[0])
        if _check_state(r, dst, size, line, cols[2]) and ok_src and 0 <= label <= MAX_TCT_LABEL:
            r.error(
                "E905",
                f"state {src} has event {label} to both {delta[src][label]} and {dst}",
                line,
                cols[0],
                len(str(src)),
                "ADS automata are deterministic: keep one of the two transitions",
            )
    return delta


def _check_state(r: _Reader, state: int, size: int, line: int, col: int) -> bool:
    if 0 <= state < size:
        return True
    r.error(
        "E903",
        f"state {state} out of range (states are 0 to {size - 1})"
        if size
        else f"state {state} in an automaton of size 0",
        line,
        col,
        len(str(state)),
        f"raise the state size (line {r.size_line}) or fix the state number",
    )
    return False


def read_ads(path: str | Path, state_map: bool = False) -> Automaton:
    """Read a TCT ADS file; a missing or unreadable file is error E901, and so
    is a directory, device or FIFO, or a file over 16 MiB.

    With ``state_map``, a ``NAME.json`` written beside it by :func:`write_ads`
    restores the state labels and the original event labels, names and
    controllability (a map that does not fit the file is ignored).
    """
    path = Path(path)
    try:
        text = read_limited(path, MAX_FILE_BYTES).decode("utf-8", errors="replace")
    except (OSError, FileRefused) as exc:
        reason = f"it {exc}" if isinstance(exc, FileRefused) else exc.strerror or str(exc)
        raise DiagnosticError(
            Diagnostic(
                "E901",
                f"cannot read {path}: {reason}",
                None,
                "check the file name (TCT files end in .ADS; a file holds at most 16 MiB)",
            )
        ) from None
    g = parse_ads(text, str(path))
    if state_map and path.with_suffix(".json").is_file():
        return _apply_state_map(g, path.with_suffix(".json"))
    return g


def _apply_state_map(g: Automaton, json_path: Path) -> Automaton:
    try:
        data = json.loads(read_limited(json_path, MAX_FILE_BYTES))
        states = data["states"]
        if any(_depth(states[str(i)]) > MAX_LABEL_DEPTH for i in range(g.num_states)):
            return g
        labels = [label_from_json(states[str(i)]) for i in range(g.num_states)]
        events = {int(k): v for k, v in data.get("events", {}).items()}
        mapping = {
            label: Event(int(events[label]["original"]), bool(events[label]["controllable"]), events[label].get("name"))
            for label in g.events
            if label in events
        }
        restored = relabel(g, mapping)
    except (ValueError, KeyError, TypeError, AttributeError, OSError, OverflowError, RecursionError, FileRefused):
        return g
    return Automaton(g.name, restored.events, restored.delta, restored.initial, restored.marked, labels)


def _depth(data: object) -> int:
    """How deep lists nest in JSON data (a label), counted without recursion."""
    deepest, todo = 0, [(data, 0)]
    while todo:
        item, depth = todo.pop()
        if isinstance(item, list):
            if depth + 1 > MAX_LABEL_DEPTH:
                return depth + 1
            deepest = max(deepest, depth + 1)
            todo.extend((x, depth + 1) for x in item)
    return deepest
