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

from ..diagnostics import Diagnostic, DiagnosticError
from .model import AutomatonDecl, Composition, Model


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


def build_automaton(decl: AutomatonDecl, known: dict | None = None):
    """One declared automaton as a kernel :class:`Automaton` (events named
    from ``known``, :func:`file_events`, where the declaration leaves the
    name out)."""
    from ..automata import Automaton, Event

    known = known or {}
    index = {name: i for i, name in enumerate(decl.states)}
    events = [known.get(e.label) or Event(e.label, e.controllable, e.name) for e in decl.events]
    triples = [(index[a], label, index[b]) for a, label, b in decl.transitions]
    return Automaton.build(
        decl.name, events, len(decl.states), triples, initial=index[decl.initial],
        marked=sorted(index[m] for m in decl.marked), state_labels=decl.states,
    )


def evaluate(model: Model) -> dict:
    """``name -> Automaton`` for every declared automaton and composition, in file order."""
    results: dict = {}
    known = file_events(model)
    for decl in model.automata:
        results[decl.name] = build_automaton(decl, known)
    for comp in model.compositions:
        results[comp.name] = _apply(comp, results, known)
    return results


def _apply(comp: Composition, results: dict, known: dict):
    from .. import automata as kernel

    # The check leaves automaton names (str) and event lists (tuple of labels).
    operands = [results[a] for a in comp.args if isinstance(a, str)]
    events = [a for a in comp.args if isinstance(a, tuple)]
    try:
        if comp.op in ("sync", "meet"):
            return getattr(kernel, comp.op)(*operands, name=comp.name)
        if comp.op == "supcon":
            return kernel.supcon(operands[0], operands[1], name=comp.name)
        if comp.op == "selfloop":
            return kernel.selfloop(operands[0], [known.get(e, e) for e in events[0]]).renamed(comp.name)
        return getattr(kernel, comp.op)(operands[0]).renamed(comp.name)
    except ValueError as exc:  # e.g. an event controllable in one operand, not in another
        raise DiagnosticError(Diagnostic("E608", f"{comp.name} = {comp.op}(...): {exc}", comp.span)) from None
