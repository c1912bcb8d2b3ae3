"""Automata loaded from files: ``automaton PLANT from "FACT.ADS"``.

The path is relative to the file that names it, as an include's.  A
``.gen`` file is libFAUDES', any other TCT ADS (with its state map
``NAME.json`` beside it when there is one, for event names and
controllability).  The automaton becomes a declaration like a written
one: states named by their numbers (``"0"``, ``"1"``, ...; the initial state
first), its events declared in the file's alphabet, so a loaded event must
have the same number, name and controllability as it has elsewhere in the
spec.  A file that cannot be loaded is E117 at the path, with what its
reader found (E901, the E90x/E92x codes) as notes at the file's own
positions.
"""

from __future__ import annotations

import os

from ..diagnostics import DiagnosticError, Span
from ..formats import read_automaton
from ..syntax.nodes import AutomatonStmt, EventNode, Word
from .automata import Alphabet
from .model import AutomatonDecl

MAX_NOTES = 10  # of a file's problems shown under E117


def loaded_automaton(statement: AutomatonStmt, alphabet: Alphabet) -> AutomatonDecl | None:
    """The declaration of the automaton ``statement`` loads, or None after
    reporting why it cannot be loaded."""
    assert statement.path is not None and statement.path_span is not None
    at = statement.path_span
    base = os.path.dirname(at.file) if not at.file.startswith("<") else ""
    path = os.path.normpath(os.path.join(base, statement.path))
    try:
        g = read_automaton(path, state_map=True)
    except DiagnosticError as exc:
        first = exc.diagnostics[0]
        notes = tuple((d.span, f"{d.severity}[{d.code}]: {d.message}") for d in exc.diagnostics[:MAX_NOTES] if d.span)
        more = len(exc.diagnostics) - MAX_NOTES
        alphabet.report.error(
            "E117",
            f"cannot load `{statement.path}`: {first.message}" + (f" (and {more} more problems)" if more > 0 else ""),
            at,
            first.hint,
            notes=notes,
        )
        return None
    name = statement.name.text
    if g.is_empty():
        alphabet.report.error(
            "E609",
            f"automaton {name} has no states: `{path}` holds none (or no initial state)",
            at,
            "load a file with an initial state",
        )
        return None
    assert g.initial is not None
    events = tuple(
        alphabet.declare(_event_node(ev.label, ev.name, ev.controllable, at)) for ev in sorted(g.events.values())
    )
    order = [g.initial] + [s for s in range(g.num_states) if s != g.initial]
    transitions = tuple((str(s), label, str(t)) for s, label, t in g.transitions())
    return AutomatonDecl(
        name,
        events,
        tuple(map(str, order)),
        str(g.initial),
        tuple(str(m) for m in sorted(g.marked)),
        transitions,
        statement.span,
    )


def _event_node(label: int, name: str | None, controllable: bool, at: Span) -> EventNode:
    """An event as if written ``events { LABEL NAME controllable }`` at ``at``."""
    control = Word(text="controllable" if controllable else "uncontrollable", span=at)
    return EventNode(
        label=label, label_span=at, name=None if name is None else Word(text=name, span=at), control=control, span=at
    )
