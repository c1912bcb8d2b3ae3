"""Build the plain automata of a model and evaluate its compositions.

Each :class:`AutomatonDecl` becomes an :class:`~lookahead_dsl.automata.Automaton`:
events keep their TCT labels and names, states are numbered in declaration
order with the initial state first, and ``state_labels`` are the state names.
Compositions are evaluated in file order with the kernel's operations.

An event has one name and one controllability in every automaton of a
file: an automaton that lists an event without its name, or an operation
that adds it by number (``selfloop(BUF, [11])``), takes the name another
automaton gives it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..diagnostics import Diagnostic, DiagnosticError
from .model import AutomatonDecl, Composition, Model

if TYPE_CHECKING:
    from ..automata import Automaton


def file_events(model: Model) -> dict:
    """``label -> Event`` over every declared automaton of the file, each
    with the name some declaration gives it (the check allows one name per
    label)."""
    from ..automata import Event

    events: dict = {}
    for decl in model.automata:
        for e in decl.events:
            if e.label not in events or (events[e.label].name is None and e.name is not None):
                events[e.label] = Event(e.label, e.controllable, e.name)
    return events


def build_automaton(decl: AutomatonDecl, known: dict | None = None) -> Automaton:
    """One declared automaton as a kernel :class:`Automaton` (events named
    from ``known``, :func:`file_events`, where the declaration leaves the
    name out)."""
    from ..automata import Automaton, Event

    known = known or {}
    index = {name: i for i, name in enumerate(decl.states)}
    events = [known.get(e.label) or Event(e.label, e.controllable, e.name) for e in decl.events]
    triples = [(index[a], label, index[b]) for a, label, b in decl.transitions]
    return Automaton.build(
        decl.name,
        events,
        len(decl.states),
        triples,
        initial=index[decl.initial],
        marked=sorted(index[m] for m in decl.marked),
        state_labels=decl.states,
    )


def evaluate(model: Model, warnings: list[Diagnostic] | None = None, budget: int | None = None) -> dict:
    """``name -> Automaton`` for every declared automaton and composition, in
    file order.  ``warnings`` collects what ``supcon`` finds suspicious in
    its inputs (W007, W008); products and projections above ``budget``
    states raise :class:`~lookahead_dsl.automata.BudgetExceeded`."""
    results: dict = {}
    known = file_events(model)
    for decl in model.automata:
        results[decl.name] = build_automaton(decl, known)
    for comp in model.compositions:
        if comp.op == "supcon" and warnings is not None:
            warnings += supcon_warnings(comp, results[comp.args[0]], results[comp.args[1]])
        results[comp.name] = _apply(comp, results, known, budget)
    return results


def _apply(comp: Composition, results: dict, known: dict, budget: int | None) -> Automaton:
    from .. import automata as kernel

    # The check leaves automaton names (str) and event lists (tuple of labels).
    operands = [results[a] for a in comp.args if isinstance(a, str)]
    events = [[known.get(e, e) for e in a] for a in comp.args if isinstance(a, tuple)]
    try:
        if comp.op in ("sync", "meet"):
            return getattr(kernel, comp.op)(*operands, name=comp.name, budget=budget)
        if comp.op == "supcon":
            return kernel.supcon(operands[0], operands[1], name=comp.name, budget=budget)
        if comp.op == "selfloop":
            return kernel.selfloop(operands[0], events[0]).renamed(comp.name)
        if comp.op == "project":
            return kernel.project(operands[0], [getattr(e, "label", e) for e in events[0]], comp.name, budget)
        if comp.op == "complement":
            return kernel.complement(operands[0], events[0] if events else (), comp.name)
        if comp.op == "supnorm":
            return kernel.supnorm(
                operands[0], operands[1], [getattr(e, "label", e) for e in events[0]], comp.name, budget
            )
        if comp.op == "supreduce":
            return kernel.supreduce(operands[0], operands[1], name=comp.name)
        if comp.op == "natobs":
            return kernel.natobs(operands[0], [getattr(e, "label", e) for e in events[0]], comp.name)[0]
        return getattr(kernel, comp.op)(operands[0]).renamed(comp.name)
    except ValueError as exc:  # e.g. an event controllable in one operand, not in another
        raise DiagnosticError(Diagnostic("E608", f"{comp.name} = {comp.op}(...): {exc}", comp.span)) from None


def supcon_warnings(comp: Composition, plant: Automaton, spec: Automaton) -> list[Diagnostic]:
    """W007 when the spec lacks plant events (``supcon`` disables them, so a
    missing uncontrollable one empties every state that enables it), W008
    for an input that is not trim."""
    from .. import automata as kernel

    call = f"`{comp.name} = supcon({comp.args[0]}, {comp.args[1]})`"
    found = []
    missing = kernel.missing_events(plant, spec)
    if missing:
        shown = ", ".join(str(l) if plant.events[l].name is None else f"{l} ({plant.events[l].name})" for l in missing)
        found.append(
            Diagnostic(
                "W007",
                f"{call}: the spec {spec.name} lacks the plant's events {shown}, so the supervisor disables "
                "them"
                + (
                    " (an uncontrollable one removes every state where the plant enables it)"
                    if any(not plant.events[l].controllable for l in missing)
                    else ""
                ),
                comp.span,
                f"to leave them free, selfloop the spec: `spec {spec.name}_ALL = selfloop({spec.name}, "
                f"[{', '.join(map(str, missing))}])`",
                severity="warning",
            )
        )
    for role, g in (("plant", plant), ("spec", spec)):
        stuck = kernel.non_trim_states(g)
        if stuck:
            found.append(
                Diagnostic(
                    "W008",
                    f"{call}: the {role} {g.name} is not trim ({stuck:,} of {g.num_states:,} states "
                    f"{'is' if stuck == 1 else 'are'} unreachable or cannot reach a marker state)",
                    comp.span,
                    f"supcon keeps only states that can reach a marker state; check {g.name}'s marker states, or "
                    f"see what remains with `automaton {g.name}_TRIM = trim({g.name})`",
                    severity="warning",
                )
            )
    return found
