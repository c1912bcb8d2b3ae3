"""Syntax tree -> checked :class:`~lookahead_dsl.semantics.model.Model`.

Every check collects into one :class:`Report`; nothing raises on the user's
input.  :func:`check_text` returns the model (None when there are errors) and
all diagnostics sorted by position.
"""

from __future__ import annotations

from typing import TypeVar

from ..diagnostics import Diagnostic, DiagnosticError, Span
from ..syntax.nodes import (
    Arrive,
    AutomatonStmt,
    CalibrationBlock,
    ChangeStmt,
    CompositionStmt,
    HostBlock,
    LayoutBlock,
    LookaheadStmt,
    MutexStmt,
    RobotStmt,
    SchemeBlock,
    Statement,
    WarehouseStmt,
)
from . import automata, files, grid, robots, rules, settings, work
from .loaded import loaded_automaton
from .model import (
    AutomatonDecl,
    Calibration,
    Change,
    Composition,
    EventScheme,
    Host,
    Layout,
    Lookahead,
    Model,
    Mutex,
    Robot,
    Warehouse,
)
from .report import Report
from .values import Values


def check_text(text: str, file: str = "<string>") -> tuple[Model | None, list[Diagnostic]]:
    """Check ``text`` (named ``file``); a syntax error gives ([that error])."""
    report = Report()
    try:
        statements = files.gather(file, text, report)
    except DiagnosticError as exc:
        return None, report.sorted() + list(exc.diagnostics)
    if any(d.code in UNREAD for d in report.diagnostics):
        return None, report.sorted()  # what follows would report what the missing file defines
    model = build(file, statements, report)
    if not report.has_errors:  # the robot models' path work, before any command builds one
        work.check_path_work(model, report)
    return (None if report.has_errors else model), report.sorted()


# Includes that could not be read: the checks stop after them.
UNREAD = ("E101", "E102", "E115")


def check_file(path: str) -> tuple[Model | None, list[Diagnostic]]:
    """Read and check a file."""
    try:
        text = files.read_source(path)
    except DiagnosticError as exc:
        return None, list(exc.diagnostics)
    return check_text(text, path)


def build(file: str, statements: list[Statement], report: Report) -> Model:
    """All checks, in dependency order; the model of what passed."""
    singles = _singles(statements, report)
    values = Values(report)
    values.declare_all(statements)
    warehouse = _warehouse(singles, values, report)
    scheme_block = _single(singles, SchemeBlock)
    scheme = settings.scheme(scheme_block, values, report) if scheme_block is not None else EventScheme()
    calibration = _calibration(_single(singles, CalibrationBlock), report)
    context = robots.RobotContext(warehouse, scheme, calibration, values, report)
    robot_list = _robots(statements, context, WarehouseStmt in singles)
    changes = _changes(statements, context)
    mutexes = _mutexes(statements, context)
    all_robots = robot_list + [c.robot for c in changes if c.robot is not None and c.robot.id not in context.known]
    rules.event_clashes(all_robots, context)
    rules.shared_places(robot_list, context)
    if len(all_robots) > 1 and not mutexes and warehouse is not None:
        report.warning(
            "W004",
            "no `mutex` rule: the default applies (no two robots in one grid cell)",
            all_robots[1].span,
            "write `mutex cells except waiting delivery` to say so",
        )
    decls, comps = _automata(statements, report)
    line = _single(singles, LookaheadStmt)
    host, layout = _single(singles, HostBlock), _single(singles, LayoutBlock)
    line_settings = settings.lookahead(line, values, report) if line is not None else Lookahead()
    if line is not None:
        _local_reading_without_zones(line, line_settings, mutexes, report)
    return Model(
        file=file,
        warehouse=warehouse,
        scheme=scheme,
        robots=tuple(sorted(robot_list, key=lambda r: r.id)),
        mutex=tuple(mutexes),
        lookahead=line_settings,
        host=settings.host(settings.read_settings(host, report)) if host is not None else Host(),
        layout=settings.layout(settings.read_settings(layout, report)) if layout is not None else Layout(),
        changes=tuple(sorted(changes, key=lambda c: c.step)),
        automata=tuple(decls),
        compositions=tuple(comps),
        constants=values.numeric(),
    )


_Single = WarehouseStmt | SchemeBlock | LookaheadStmt | HostBlock | LayoutBlock | CalibrationBlock
# Statements that may appear once per file (includes count).
SINGLE = (WarehouseStmt, SchemeBlock, LookaheadStmt, HostBlock, LayoutBlock, CalibrationBlock)
S = TypeVar("S", WarehouseStmt, SchemeBlock, LookaheadStmt, HostBlock, LayoutBlock, CalibrationBlock)


def _singles(statements: list[Statement], report: Report) -> dict[type, _Single]:
    first: dict[type, _Single] = {}
    for s in statements:
        if not isinstance(s, SINGLE):
            continue
        if type(s) in first:
            report.error(
                "E109",
                f"a second `{s.kind}` block",
                _head(s),
                "merge it into the first one",
                notes=((_head(first[type(s)]), "the first one"),),
            )
            continue
        first[type(s)] = s
    return first


def _single(singles: dict[type, _Single], kind: type[S]) -> S | None:
    """The one statement of ``kind`` in the file, if there is one."""
    found = singles.get(kind)
    return found if isinstance(found, kind) else None


def _head(s: Statement) -> Span:
    """The statement's first line, for pointing at a whole block."""
    sp = s.span
    return Span(sp.file, sp.line, sp.col, sp.line, sp.col + len(s.kind))


def _warehouse(singles: dict[type, _Single], values: Values, report: Report) -> Warehouse | None:
    block = _single(singles, WarehouseStmt)
    return grid.warehouse(block, values, report) if block is not None else None


def _calibration(block: CalibrationBlock | None, report: Report) -> Calibration:
    if block is None:
        return Calibration()
    values = settings.read_settings(block, report)
    settings.calibration_pairs({**_ports(Calibration()), **values}, block.span, report)
    return settings.calibration(values)


def _ports(c: Calibration) -> dict:
    return {k: getattr(c, k) for k in ("left_motor", "right_motor", "left_sensor", "right_sensor")}


def _robots(statements: list[Statement], context: robots.RobotContext, has_warehouse: bool) -> list[Robot]:
    out = []
    needs_warehouse: Statement | None = None
    for s in statements:
        if isinstance(s, RobotStmt):
            r = robots.robot(s, context)
            if r is not None:
                out.append(r)
            needs_warehouse = needs_warehouse or s
        elif isinstance(s, ChangeStmt) and needs_warehouse is None:
            needs_warehouse = s
    if needs_warehouse is not None and not has_warehouse:
        context.report.error(
            "E207",
            "robots need a `warehouse { ... }` block",
            _head(needs_warehouse),
            "add `warehouse { grid 7 x 10 storage CELLS }`",
        )
    return out


def _changes(statements: list[Statement], context: robots.RobotContext) -> list[Change]:
    failed: dict[int, int] = {}
    out: list[Change] = []
    ordered = sorted(
        (s for s in statements if isinstance(s, ChangeStmt)), key=lambda s: context.values.number(s.step) or 0
    )
    for s in ordered:
        rid = s.what.id.value if isinstance(s.what, Arrive) else None
        if rid is not None and rid not in context.known and rid not in context.arrivals:
            context.arrivals[rid] = context.values.number(s.step) or 0
    for s in ordered:
        out += rules.change(s, context, failed)
    return out


def _local_reading_without_zones(
    line: LookaheadStmt, lookahead: Lookahead, mutexes: list[Mutex], report: Report
) -> None:
    """The ``local`` reading keeps one local supervisor per cell: a zone rule
    (several cells, or a capacity above 1) is not one of those."""
    if lookahead.reading != "local":
        return
    zones = [m for m in mutexes if m.zone or m.capacity > 1]
    if not zones:
        return
    reading = next((o.span for o in line.options if o.group == "reading"), line.span)
    report.error(
        "E402",
        "the local reading keeps one supervisor per cell and cannot hold a zone rule",
        reading,
        "read the lookahead as a window or a horizon, or write the zone as `mutex cells ...`",
        notes=tuple((m.span, "the zone rule") for m in zones if m.span is not None),
    )


def _mutexes(statements: list[Statement], context: robots.RobotContext) -> list[Mutex]:
    names: dict[str, Span] = {}
    found = [rules.mutex(s, context, names) for s in statements if isinstance(s, MutexStmt)]
    return [m for m in found if m is not None]


def _automata(statements: list[Statement], report: Report) -> tuple[list[AutomatonDecl], list[Composition]]:
    alphabet = automata.Alphabet(report)
    defined: dict[str, Span] = {}
    named = [s for s in statements if isinstance(s, (AutomatonStmt, CompositionStmt))]
    later = {s.name.text: s.name.span for s in named}
    decls: list[AutomatonDecl] = []
    comps: list[Composition] = []
    for s in named:
        name = s.name
        later.pop(name.text, None) if name.text not in defined else None
        if name.text in defined:
            report.error(
                "E105",
                f"`{name.text}` is defined twice",
                name.span,
                notes=((defined[name.text], "first defined here"),),
            )
            continue
        if isinstance(s, AutomatonStmt):
            decl = loaded_automaton(s, alphabet) if s.path is not None else automata.automaton(s, alphabet)
            decls += [decl] if decl is not None else []
        else:
            comp = automata.composition(s, defined, later, alphabet)
            comps += [comp] if comp is not None else []
        defined[name.text] = name.span
    return decls, comps
