"""Syntax tree -> checked :class:`~lookahead_dsl.semantics.model.Model`.

Every check collects into one :class:`Report`; nothing raises on the user's
input.  :func:`check_text` returns the model (None when there are errors) and
all diagnostics sorted by position.
"""

from __future__ import annotations

from ..diagnostics import Diagnostic, DiagnosticError, Span
from ..syntax.tree import Statement
from . import automata, files, grid, robots, rules, settings
from .model import Calibration, EventScheme, Host, Layout, Lookahead, Model, Warehouse
from .report import Report
from .values import Values

# Statements that may appear once per file (includes count).
SINGLE = ("warehouse", "events", "lookahead", "host", "layout", "calibration")


def check_text(text: str, file: str = "<string>") -> tuple[Model | None, list[Diagnostic]]:
    """Check ``text`` (named ``file``); a syntax error gives ([that error])."""
    report = Report()
    try:
        statements = files.gather(file, text, report)
    except DiagnosticError as exc:
        return None, report.sorted() + list(exc.diagnostics)
    model = build(file, statements, report)
    return (None if report.has_errors else model), report.sorted()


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
    scheme = settings.scheme(singles["events"].fields["block"], values, report) if "events" in singles else EventScheme()
    calibration = _calibration(singles, report)
    fleet = robots.Fleet(warehouse, scheme, calibration, values, report)
    robot_list = _robots(statements, fleet, "warehouse" in singles)
    changes = _changes(statements, fleet)
    mutexes = _mutexes(statements, fleet)
    all_robots = robot_list + [c.robot for c in changes if c.robot is not None and c.robot.id not in fleet.known]
    rules.event_clashes(all_robots, fleet)
    rules.shared_places(robot_list, fleet)
    if len(all_robots) > 1 and not mutexes and warehouse is not None:
        report.warning("W004", "no `mutex` rule: the default applies (no two robots in one grid cell)",
                       all_robots[1].span, "write `mutex cells except waiting delivery` to say so")
    decls, comps = _automata(statements, report)
    return Model(
        file=file,
        warehouse=warehouse,
        scheme=scheme,
        robots=tuple(sorted(robot_list, key=lambda r: r.id)),
        mutex=tuple(mutexes),
        lookahead=settings.lookahead(singles["lookahead"], values, report) if "lookahead" in singles else Lookahead(),
        host=settings.host(settings.read_settings(singles["host"].fields["block"], report)) if "host" in singles else Host(),
        layout=settings.layout(settings.read_settings(singles["layout"].fields["block"], report)) if "layout" in singles else Layout(),
        changes=tuple(sorted(changes, key=lambda c: c.step)),
        automata=tuple(decls),
        compositions=tuple(comps),
        constants=values.numeric(),
    )


def _singles(statements: list[Statement], report: Report) -> dict[str, Statement]:
    first: dict[str, Statement] = {}
    for s in statements:
        if s.kind not in SINGLE:
            continue
        if s.kind in first:
            report.error("E109", f"a second `{s.kind}` block", _head(s), "merge it into the first one",
                         notes=((_head(first[s.kind]), "the first one"),))
            continue
        first[s.kind] = s
    return first


def _head(s: Statement) -> Span:
    """The statement's first line, for pointing at a whole block."""
    sp = s.span
    return Span(sp.file, sp.line, sp.col, sp.line, sp.col + len(s.kind))


def _warehouse(singles: dict[str, Statement], values: Values, report: Report) -> Warehouse | None:
    if "warehouse" not in singles:
        return None
    return grid.warehouse(singles["warehouse"].fields["block"], values, report)


def _calibration(singles: dict[str, Statement], report: Report) -> Calibration:
    if "calibration" not in singles:
        return Calibration()
    block = singles["calibration"].fields["block"]
    values = settings.read_settings(block, report)
    settings.calibration_pairs({**_ports(Calibration()), **values}, block.span, report)
    return settings.calibration(values)


def _ports(c: Calibration) -> dict:
    return {k: getattr(c, k) for k in ("left_motor", "right_motor", "left_sensor", "right_sensor")}


def _robots(statements: list[Statement], fleet: robots.Fleet, has_warehouse: bool) -> list:
    out = []
    needs_warehouse = None
    for s in statements:
        if s.kind == "robot":
            r = robots.robot(s, fleet)
            if r is not None:
                out.append(r)
            needs_warehouse = needs_warehouse or s
        elif s.kind == "change" and needs_warehouse is None:
            needs_warehouse = s
    if needs_warehouse is not None and not has_warehouse:
        fleet.report.error("E207", "robots need a `warehouse { ... }` block", _head(needs_warehouse),
                           "add `warehouse { grid 7 x 10 storage CELLS }`")
    return out


def _changes(statements: list[Statement], fleet: robots.Fleet) -> list:
    failed: dict[int, int] = {}
    out = []
    ordered = sorted((s for s in statements if s.kind == "change"),
                     key=lambda s: fleet.values.number(s.fields["step"]) or 0)
    for s in ordered:
        what = s.fields["what"]
        rid = what.args[0].value if what.key == "arrive" else None
        if rid is not None and rid not in fleet.known and rid not in fleet.arrivals:
            fleet.arrivals[rid] = fleet.values.number(s.fields["step"]) or 0
    for s in ordered:
        out += rules.change(s, fleet, failed)
    return out


def _mutexes(statements: list[Statement], fleet: robots.Fleet) -> list:
    names: dict[str, Span] = {}
    found = [rules.mutex(s, fleet, names) for s in statements if s.kind == "mutex"]
    return [m for m in found if m is not None]


def _automata(statements: list[Statement], report: Report):
    alphabet = automata.Alphabet(report)
    defined: dict[str, Span] = {}
    later = {s.fields["name"].text: s.fields["name"].span for s in statements if s.kind in ("automaton", "composition")}
    decls, comps = [], []
    for s in statements:
        if s.kind not in ("automaton", "composition"):
            continue
        name = s.fields["name"]
        later.pop(name.text, None) if name.text not in defined else None
        if name.text in defined:
            report.error("E105", f"`{name.text}` is defined twice", name.span,
                         notes=((defined[name.text], "first defined here"),))
            continue
        if s.kind == "automaton":
            decl = automata.automaton(s, alphabet)
            decls += [decl] if decl is not None else []
        else:
            comp = automata.composition(s, defined, later, alphabet)
            comps += [comp] if comp is not None else []
        defined[name.text] = name.span
    return decls, comps
