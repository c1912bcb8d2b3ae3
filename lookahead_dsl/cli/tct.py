"""``lookahead tct PROC OUT IN...``: TCT's procedures on ADS files.

As in TCT the output comes first; its name is the output file's stem.
Every written ``.ADS`` gets its state map in ``NAME.json`` beside it, and
an input's map, when present, is read back (product states keep their
components' labels across files).
``nonconflict`` and ``isomorph`` exit 0 when the answer is yes, 1 when no.
"""

from __future__ import annotations

import argparse
import sys
from math import prod
from pathlib import Path
from typing import Callable

from .. import api
from ..automata.structure import MAX_TCT_LABEL
from ..diagnostics import Diagnostic, DiagnosticError
from . import _output

DEFAULT_BUDGET = 2_000_000

# procedure: (help, output file kind or None, number of inputs: int or "+")
PROCEDURES = {
    "sync": ("synchronous product of two or more automata", "OUT.ADS", "+"),
    "meet": ("meet (product, every event synchronised) of two or more automata", "OUT.ADS", "+"),
    "supcon": ("supervisor: supremal controllable nonblocking sublanguage", "OUT.ADS", ("PLANT.ADS", "SPEC.ADS")),
    "trim": ("reachable and coreachable part", "OUT.ADS", ("IN.ADS",)),
    "selfloop": ("add self-loops on the given events at every state", "OUT.ADS", ("IN.ADS",)),
    "allevents": ("one marked state with a self-loop on every event", "OUT.ADS", ("IN.ADS",)),
    "condat": ("control data: disabled controllable events per supervisor state", "OUT.TXT",
               ("PLANT.ADS", "SUP.ADS")),
    "nonconflict": ("is meet(A, B) nonblocking?", None, ("A.ADS", "B.ADS")),
    "isomorph": ("are A and B the same automaton up to state numbers?", None, ("A.ADS", "B.ADS")),
    "dot": ("Graphviz DOT of an automaton", "OUT.dot", ("IN.ADS",)),
    "info": ("sizes, marker states and events of an automaton", None, ("FILE.ADS",)),
}


def register(subparsers) -> None:
    """Add ``tct`` and one sub-parser per procedure."""
    p = subparsers.add_parser("tct", help="TCT procedures on ADS files (output first)",
                              description=__doc__.splitlines()[0])
    procs = p.add_subparsers(dest="procedure", metavar="PROC")
    for name, (text, out, inputs) in PROCEDURES.items():
        q = procs.add_parser(name, help=text, description=text)
        if out:
            q.add_argument("output", metavar=out)
        if inputs == "+":
            q.add_argument("inputs", metavar="IN.ADS", nargs="+")
        else:
            for metavar in inputs:
                q.add_argument("inputs", metavar=metavar, nargs=1, action="extend")
        if name == "selfloop":
            q.add_argument("events", metavar="EVENT", type=int, nargs="+", help="TCT event labels")
        q.add_argument("--json", action="store_true", help="print the result as JSON")
        if name in ("sync", "meet", "supcon"):
            q.add_argument("--budget", type=_output.positive_number("the budget"), default=DEFAULT_BUDGET,
                           help=f"largest product to build (default {DEFAULT_BUDGET:,} states)")
        q.set_defaults(func=run)
    p.set_defaults(func=lambda args: _usage(p))


def _usage(p: argparse.ArgumentParser) -> int:
    p.print_help(sys.stderr)
    return 2


def run(args) -> int:
    """Run one procedure; budget and write failures become diagnostics."""
    handler: Callable = globals()["_" + args.procedure]
    try:
        return handler(args)
    except api.BudgetExceeded as exc:
        raise DiagnosticError(Diagnostic("E910", f"{args.procedure}: {exc}", None,
                                         "raise --budget, or split the problem")) from None
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise DiagnosticError(_output.write_error(exc, getattr(args, "output", None))) from None


def _read_all(paths) -> list:
    """Read every input; report all files' errors together."""
    autos, errors = [], []
    for path in paths:
        try:
            autos.append(api.read_ads(path, state_map=True))
        except DiagnosticError as exc:
            errors += exc.diagnostics
    if errors:
        raise DiagnosticError(errors)
    return autos


def _summary(g) -> dict:
    return {"name": g.name, "states": g.num_states, "transitions": g.num_transitions, "marked": len(g.marked)}


def _write(args, g) -> int:
    name = Path(args.output).stem
    result = api.write_ads(g.renamed(name), args.output)
    if result.warnings:
        _output.print_diagnostics(result.warnings)
    if args.json:
        _output.print_json({**_summary(g), "name": name, "file": str(args.output)})
    else:
        print(f"{name} ({g.num_states},{g.num_transitions})")
    return 0


def _counted(autos: list, budget: int, shared_only: bool = True) -> list:
    """``autos``, once their product is known to fit ``budget`` states: when
    the sizes multiply past it, the reachable product is counted first (a few
    dozen bytes a state), so an oversized one is refused before it is built."""
    if prod(g.num_states for g in autos) > budget:
        api.product_size(*autos, shared_only=shared_only, limit=budget)
    return autos


def _sync(args) -> int:
    return _write(args, api.sync(*_counted(_read_all(args.inputs), args.budget), budget=args.budget))


def _meet(args) -> int:
    return _write(args, api.meet(*_counted(_read_all(args.inputs), args.budget, False), budget=args.budget))


def _supcon(args) -> int:
    plant, spec = _counted(_read_all(args.inputs), args.budget, False)
    return _write(args, api.supcon(plant, spec, budget=args.budget))


def _trim(args) -> int:
    (g,) = _read_all(args.inputs)
    return _write(args, api.trim(g))


def _selfloop(args) -> int:
    (g,) = _read_all(args.inputs)
    bad = [e for e in args.events if not 0 <= e <= MAX_TCT_LABEL]
    if bad:
        raise DiagnosticError(Diagnostic("E906", f"event label {bad[0]} out of range", None,
                                         f"TCT labels are 0 to {MAX_TCT_LABEL}"))
    return _write(args, api.selfloop(g, args.events))


def _allevents(args) -> int:
    (g,) = _read_all(args.inputs)
    return _write(args, api.allevents(g))


def _condat(args) -> int:
    plant, sup = _read_all(args.inputs)
    data = api.condat(plant, sup)
    controllable = api.is_controllable(plant, sup)
    name = Path(args.output).stem
    lines = [f"{name}    # condat of {sup.name} w.r.t. {plant.name}", "",
             "Control data are displayed as a list of supervisor states",
             "where disabling occurs, together with the events that must",
             "be disabled there.", "",
             f"{sup.name} is {'CONTROLLABLE' if controllable else 'NOT CONTROLLABLE'}", "",
             "control data:", ""]
    lines += [f"{state}:   " + "   ".join(str(e) for e in events) for state, events in data.items()]
    Path(args.output).write_text("\n".join(lines) + "\n", encoding="utf-8")
    if args.json:
        _output.print_json({"name": name, "controllable": controllable,
                            "disabled": {str(s): e for s, e in data.items()}})
    else:
        print(f"{name}: {sup.name} is {'controllable' if controllable else 'NOT controllable'}; "
              f"disabling at {len(data)} state{'s' * (len(data) != 1)}")
    return 0


def _answer(args, question: str, yes: bool, words: tuple[str, str]) -> int:
    if args.json:
        _output.print_json({question: yes})
    else:
        print(words[0] if yes else words[1])
    return 0 if yes else 1


def _nonconflict(args) -> int:
    a, b = _read_all(args.inputs)
    return _answer(args, "nonconflicting", api.nonconflict(a, b),
                   (f"{a.name} and {b.name} are nonconflicting", f"{a.name} and {b.name} are conflicting"))


def _isomorph(args) -> int:
    a, b = _read_all(args.inputs)
    return _answer(args, "isomorphic", api.isomorph(a, b),
                   (f"{a.name} and {b.name} are isomorphic", f"{a.name} and {b.name} are not isomorphic"))


def _dot(args) -> int:
    (g,) = _read_all(args.inputs)
    api.write_dot(g, args.output)
    if args.json:
        _output.print_json({**_summary(g), "file": str(args.output)})
    else:
        print(f"{Path(args.output)}: {g.name} ({g.num_states},{g.num_transitions})")
    return 0


def _info(args) -> int:
    (g,) = _read_all(args.inputs)
    events = sorted(g.events)
    data = {
        **_summary(g),
        "events": events,
        "controllable": [e for e in events if g.events[e].controllable],
        "uncontrollable": [e for e in events if not g.events[e].controllable],
        "marker_states": sorted(g.marked),
        "nonblocking": api.is_nonblocking(g),
    }
    if args.json:
        _output.print_json(data)
        return 0
    print(f"{g.name}: {g.num_states} states, {g.num_transitions} transitions, {len(g.marked)} marked")
    print(f"  events: {' '.join(map(str, events)) or '-'}")
    print(f"  controllable: {' '.join(map(str, data['controllable'])) or '-'}")
    print(f"  marker states: {' '.join(map(str, data['marker_states'])) or '-'}")
    print(f"  {'nonblocking' if data['nonblocking'] else 'blocking'}")
    return 0
