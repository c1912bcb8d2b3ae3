"""Build the plain automata of a model and evaluate its compositions.

Each :class:`AutomatonDecl` becomes an :class:`~lookahead_dsl.automata.Automaton`:
events keep their TCT labels and names, states are numbered in declaration
order with the initial state first, and ``state_labels`` are the state names.
Compositions are evaluated in file order with the kernel's operations.
"""

from __future__ import annotations

from ..diagnostics import Diagnostic, DiagnosticError
from .model import AutomatonDecl, Composition, Model


def build_automaton(decl: AutomatonDecl):
    """One declared automaton as a kernel :class:`Automaton`."""
    from ..automata import Automaton, Event

    index = {name: i for i, name in enumerate(decl.states)}
    events = [Event(e.label, e.controllable, e.name) for e in decl.events]
    triples = [(index[a], label, index[b]) for a, label, b in decl.transitions]
    return Automaton.build(
        decl.name, events, len(decl.states), triples, initial=index[decl.initial],
        marked=sorted(index[m] for m in decl.marked), state_labels=decl.states,
    )


def evaluate(model: Model) -> dict:
    """``name -> Automaton`` for every declared automaton and composition, in file order."""
    results: dict = {}
    for decl in model.automata:
        results[decl.name] = build_automaton(decl)
    for comp in model.compositions:
        results[comp.name] = _apply(comp, results)
    return results


def _apply(comp: Composition, results: dict):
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
            return kernel.selfloop(operands[0], list(events[0])).renamed(comp.name)
        return getattr(kernel, comp.op)(operands[0]).renamed(comp.name)
    except ValueError as exc:  # e.g. an event controllable in one operand, not in another
        raise DiagnosticError(Diagnostic("E608", f"{comp.name} = {comp.op}(...): {exc}", comp.span)) from None
