"""Settings blocks (calibration, host, layout), the event scheme and lookahead."""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..diagnostics import Span, did_you_mean
from ..syntax.nodes import (
    AdmitOption,
    AttitudeOption,
    ChoiceOption,
    DecomposeOption,
    GuardOption,
    LookaheadOption,
    LookaheadStmt,
    Offset,
    ReadingOption,
    SchemeBlock,
    SeedOption,
    Setting,
    SettingsBlock,
    ShortestOption,
    SlackOption,
    Word,
)
from .model import Calibration, EventScheme, Host, Layout, Lookahead
from .options import (
    ATTITUDES,
    CHOICES,
    DIRECTIONS,
    GUARDS,
    LINE_COLORS,
    MOTOR_PORTS,
    ON_SILENCE,
    READINGS,
    SENSOR_PORTS,
    TRANSPORTS,
    T,
    member,
    spelled,
)
from .report import Report
from .values import Values


@dataclass(frozen=True)
class Field:
    """What a setting accepts: ``number`` (int or float), ``int`` or ``word``."""

    kind: str
    choices: tuple[str, ...] = ()
    low: float | None = None  # inclusive
    high: float | None = None  # inclusive
    positive: bool = False


CALIBRATION = {
    "wheel_diameter": Field("number", positive=True),
    "axle_track": Field("number", positive=True),
    "drive_speed": Field("number", positive=True),
    "turn_rate": Field("number", positive=True),
    "kp": Field("number", low=0),
    "line_threshold": Field("number", low=0, high=100),
    "line_color": Field("word", LINE_COLORS),
    "left_motor": Field("word", MOTOR_PORTS),
    "right_motor": Field("word", MOTOR_PORTS),
    "left_sensor": Field("word", SENSOR_PORTS),
    "right_sensor": Field("word", SENSOR_PORTS),
    "sensor_offset": Field("number", low=0),
}
HOST = {
    "address": Field("word"),
    "port": Field("int", low=1, high=65535),
    "transport": Field("word", TRANSPORTS),
    "heartbeat": Field("number", positive=True),
    "on_silence": Field("word", ON_SILENCE),
}
LAYOUT = {
    "cell_mm": Field("number", positive=True),
    "parking_side": Field("word", DIRECTIONS),
    "delivery_side": Field("word", DIRECTIONS),
}
SCHEMAS = {"calibration": CALIBRATION, "host": HOST, "layout": LAYOUT}


def read_settings(block: SettingsBlock, report: Report) -> dict[str, int | float | str]:
    """Check a settings block against its schema; the values that pass."""
    schema = SCHEMAS[block.kind]
    seen: dict[str, Span] = {}
    out: dict[str, int | float | str] = {}
    for s in block.items:
        key = s.key.text
        if key not in schema:
            hint = did_you_mean(key, schema) or "settings here: " + ", ".join(schema)
            report.error("E111", f"unknown {block.kind} setting `{key}`", s.key.span, hint)
            continue
        if key in seen:
            report.error("E110", f"`{key}` is set twice", s.key.span, notes=((seen[key], "first set here"),))
            continue
        seen[key] = s.key.span
        value = _value(s, schema[key], block.kind, report)
        if value is not None:
            out[key] = value
    return out


def _value(s: Setting, f: Field, kind: str, report: Report) -> int | float | str | None:
    key, value = s.key.text, s.value
    span = s.value_span
    if f.kind == "word":
        if s.value_kind in ("int", "float") and not f.choices:
            value = str(value)
        elif s.value_kind in ("int", "float"):
            report.error("E112", f"`{key}` takes one of {', '.join(f.choices)}, not a number", span)
            return None
        if not f.choices and (not str(value).strip() or any(c.isspace() for c in str(value))):
            problem = "is empty" if not str(value).strip() else f"`{value}` has spaces in it"
            report.error(
                "E112",
                f"`{key}` {problem}: it takes a host name or address",
                span,
                'write e.g. `address "192.168.0.10"`',
            )
            return None
        if f.choices and value not in f.choices:
            hint = did_you_mean(str(value), f.choices) or "one of: " + ", ".join(f.choices)
            report.error("E112", f"`{value}` is not a {kind} {key.replace('_', ' ')}", span, hint)
            return None
        return value
    if s.value_kind not in ("int", "float") or (f.kind == "int" and s.value_kind != "int"):
        want = "a whole number" if f.kind == "int" else "a number"
        report.error("E112", f"`{key}` takes {want}, not `{value}`", span)
        return None
    assert isinstance(value, (int, float)), f"`{key}` is a {s.value_kind} setting but holds {value!r}"
    if (f.positive and value <= 0) or (f.low is not None and value < f.low) or (f.high is not None and value > f.high):
        report.error("E113", f"`{key}` {value} is out of range ({_bounds(f)})", span)
        return None
    return float(value) if f.kind == "number" else value


def _bounds(f: Field) -> str:
    if f.positive:
        return "it must be above 0"
    if f.high is None:
        return f"at least {f.low:g}"
    return f"{f.low:g} to {f.high:g}"


def calibration(values: dict, base: Calibration = Calibration()) -> Calibration:
    return replace(base, **values)


def host(values: dict) -> Host:
    return replace(Host(), **values)


def layout(values: dict) -> Layout:
    return replace(Layout(), **values)


def calibration_pairs(values: dict, span: Span, report: Report) -> None:
    """Two motors (or sensors) on one port cannot both be right."""
    for a, b in (("left_motor", "right_motor"), ("left_sensor", "right_sensor")):
        if a in values and values.get(a) == values.get(b):
            report.error(
                "E112",
                f"`{a}` and `{b}` are both on port {values[a]}",
                span,
                "each motor and each sensor needs its own port",
            )


def scheme(block: SchemeBlock, values: Values, report: Report, base: EventScheme | None = None) -> EventScheme:
    """``events { north 1 east 3 south 5 west 7 }``, optionally ``multiplier 10``."""
    base = base or EventScheme()
    offsets = dict(base.offsets)
    uncontrollable = set(base.uncontrollable)
    multiplier = base.multiplier
    seen: dict[str, Span] = {}
    for item in block.items:
        word = item.direction if isinstance(item, Offset) else Word(text="multiplier", span=item.span)
        if word.text in seen:
            report.error("E110", f"`{word.text}` is set twice", word.span, notes=((seen[word.text], "first set here"),))
            continue
        seen[word.text] = word.span
        value = values.number(item.value)
        if value is None:
            continue
        if not isinstance(item, Offset):
            multiplier = value
            continue
        offsets[word.text] = value
        control = item.control
        if control is not None:
            (uncontrollable.add if control.text == "uncontrollable" else uncontrollable.discard)(word.text)
    result = EventScheme(tuple((d, offsets[d]) for d in DIRECTIONS), multiplier, frozenset(uncontrollable))
    _check_scheme(result, {k: v for k, v in seen.items()}, block.span, report)
    return result


def _check_scheme(s: EventScheme, where: dict[str, Span], block: Span, report: Report) -> None:
    if s.multiplier < 1:
        report.error("E209", "the event multiplier must be at least 1", where.get("multiplier", block))
        return
    by_offset: dict[int, str] = {}
    for d, o in s.offsets:
        span = where.get(d, block)
        if o >= s.multiplier:
            report.error(
                "E209",
                f"offset {o} for {d} is not below the multiplier {s.multiplier}",
                span,
                "robot k's event is multiplier*k + offset, so offsets must be 0..multiplier-1",
            )
        elif o in by_offset:
            report.error(
                "E209", f"{by_offset[o]} and {d} have the same offset {o}", span, "each direction needs its own event"
            )
        by_offset.setdefault(o, d)


def lookahead(statement: LookaheadStmt, values: Values, report: Report) -> Lookahead:
    """``lookahead 3 optimistic window [shortest|slack K] [choice X] [seed S] [decompose]
    [grow M] [guard off|filter|rescue|plan] [admit K]``."""
    line = Lookahead()
    given: set[str] = set()  # the fields set from the text (a bad value sets nothing)
    n = values.number(statement.n)
    if n is not None and n < 1:
        report.error(
            "E401",
            f"lookahead {n} is below 1",
            statement.n.span,
            "the supervisor must look at least one step ahead: `lookahead 1`",
        )
    elif n is not None:
        line = replace(line, n=n)
        given.add("n")
    groups: dict[str, Span] = {}
    for opt in statement.options:
        if opt.group in groups:
            report.error(
                "E402",
                f"`{opt.key}` conflicts with an earlier {opt.group} setting",
                opt.span,
                notes=((groups[opt.group], "set here"),),
            )
            continue
        groups[opt.group] = opt.span
        line = _option(opt, line, given, values, report)
    if "seed" in given and line.choice != "random":
        report.warning("W006", "a seed only matters with `choice random`", groups["seed"])
    if "grow" in given and "n" in given and line.grow <= line.n:
        report.error(
            "E405",
            f"`grow {line.grow}` is not above the lookahead {line.n}",
            groups["grow"],
            f"grow retries with lookahead {line.n + 1} .. M when nothing is enabled: "
            f"write `grow {line.n + 1}` or more, or leave it out",
        )
        line = replace(line, grow=0)
    if line.guard == "plan" and line.admit is not None:
        report.error(
            "E407",
            f"`admit {line.admit}` does not go with `guard plan`",
            groups["admit"],
            "the plan already says when each robot enters; a robot held outside could keep "
            "the robots on the grid waiting for it: leave `admit` out",
            notes=((groups["guard"], "the plan guard is chosen here"),),
        )
        line = replace(line, admit=None)
        groups.pop("admit")
    return replace(line, written=tuple(sorted(groups)), span=statement.span)


def _option(opt: LookaheadOption, line: Lookahead, given: set[str], values: Values, report: Report) -> Lookahead:
    """``line`` with one option of the lookahead line applied."""
    if isinstance(opt, AttitudeOption):
        return replace(line, attitude=spelled(opt.word.text, ATTITUDES, opt.span))
    if isinstance(opt, ReadingOption):
        return replace(line, reading=spelled(opt.word.text, READINGS, opt.span))
    if isinstance(opt, DecomposeOption):
        return replace(line, decompose=True)
    if isinstance(opt, ShortestOption):
        return replace(line, path="shortest")
    if isinstance(opt, ChoiceOption):
        choice = _named(opt.name, CHOICES, "E403", "choice policy", "choices", report)
        return line if choice is None else replace(line, choice=choice)
    if isinstance(opt, GuardOption):
        guard = _named(opt.name, GUARDS, "E404", "blocking guard", "guards", report)
        return line if guard is None else replace(line, guard=guard)
    number = values.number(opt.value)
    if number is None:
        return line
    given.add(opt.key)
    if isinstance(opt, SlackOption):
        return replace(line, path="slack", slack=number)
    if isinstance(opt, SeedOption):
        return replace(line, seed=number)
    if isinstance(opt, AdmitOption):
        if number < 1:
            given.discard(opt.key)
            report.error(
                "E406",
                f"admit {number} lets no robot onto the grid",
                opt.value.span,
                "`admit K` keeps at most K robots on the grid at once: K must be at least 1",
            )
            return line
        return replace(line, admit=number)
    return replace(line, grow=number)


def _named(name: Word, allowed: tuple[T, ...], code: str, what: str, plural: str, report: Report) -> T | None:
    """An option that takes one of a few names (``choice``, ``guard``); None after an error."""
    found = member(name.text, allowed)
    if found is None:
        hint = did_you_mean(name.text, allowed) or f"{plural}: " + ", ".join(allowed)
        report.error(code, f"unknown {what} `{name.text}`", name.span, hint)
    return found
