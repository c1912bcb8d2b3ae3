"""``lookahead tct PROC OUT IN...``: TCT's procedures on ADS and libFAUDES files.

As in TCT the output comes first; its name is the output file's stem.  A
file ending in ``.gen`` is libFAUDES' (read and written as such), any other
TCT ADS.  Every written ``.ADS`` gets its state map in ``NAME.json`` beside
it, and an input's map, when present, is read back (product states keep
their components' labels across files).  Event lists (``project``'s null
events, ``complement``'s extra ones) are comma-separated labels or names.
``nonconflict`` and ``isomorph`` exit 0 when the answer is yes, 1 when no.
"""

from __future__ import annotations

import argparse
import sys
from math import prod
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Sequence

from ..automata.automaton import Automaton
from ..automata.structure import MAX_TCT_LABEL
from ..diagnostics import Diagnostic, DiagnosticError, Span
from . import _output

if TYPE_CHECKING:
    from .. import api
else:  # imported on first use: building the parser stays cheap
    from ._api import api

DEFAULT_BUDGET = 2_000_000

# procedure: (help, output file kind or None, inputs: names or "+", event lists: (name, required))
PROCEDURES = {
    "sync": ("synchronous product of two or more automata", "OUT.ADS", "+", ()),
    "meet": ("meet (product, every event synchronised) of two or more automata", "OUT.ADS", "+", ()),
    "supcon": ("supervisor: supremal controllable nonblocking sublanguage", "OUT.ADS", ("PLANT.ADS", "SPEC.ADS"), ()),
    "trim": ("reachable and coreachable part", "OUT.ADS", ("IN.ADS",), ()),
    "selfloop": ("add self-loops on the given events at every state", "OUT.ADS", ("IN.ADS",), ()),
    "allevents": ("one marked state with a self-loop on every event", "OUT.ADS", ("IN.ADS",), ()),
    "project": (
        "natural projection erasing the NULL events (deterministic, minimal)",
        "OUT.ADS",
        ("IN.ADS",),
        (("NULL", True),),
    ),
    "minstate": ("the minimal automaton with the same closed and marked languages", "OUT.ADS", ("IN.ADS",), ()),
    "complement": (
        "complement of the marked language over the alphabet plus EXTRA",
        "OUT.ADS",
        ("IN.ADS",),
        (("EXTRA", False),),
    ),
    "supnorm": (
        "supremal sublanguage of SPEC and PLANT normal w.r.t. PLANT (TCT's argument order)",
        "OUT.ADS",
        ("SPEC.ADS", "PLANT.ADS"),
        (("NULL", True),),
    ),
    "condat": (
        "control data: disabled controllable events per supervisor state",
        "OUT.TXT",
        ("PLANT.ADS", "SUP.ADS"),
        (),
    ),
    "supreduce": (
        "reduced supervisor with SUP's control action, from condat's DAT",
        "OUT.ADS",
        ("PLANT.ADS", "SUP.ADS", "DAT.TXT"),
        (),
    ),
    "natobs": (
        "natural observer: the projection onto IMAGE widened until it is an observer",
        "OUT.ADS",
        ("IN.ADS",),
        (("IMAGE", True),),
    ),
    "nonconflict": ("is meet(A, B) nonblocking?", None, ("A.ADS", "B.ADS"), ()),
    "isomorph": ("are A and B the same automaton up to state numbers?", None, ("A.ADS", "B.ADS"), ()),
    "dot": ("Graphviz DOT of an automaton", "OUT.dot", ("IN.ADS",), ()),
    "info": ("sizes, marker states and events of an automaton", None, ("FILE.ADS",), ()),
}
EVENT_LIST_HELP = "comma-separated event labels or names (e.g. 12,14 or break1_12)"


def register(subparsers: _output.Subparsers) -> None:
    """Add ``tct`` and one sub-parser per procedure."""
    p = subparsers.add_parser(
        "tct", help="TCT procedures on ADS and .gen files (output first)", description=__doc__.splitlines()[0]
    )
    procs = p.add_subparsers(dest="procedure", metavar="PROC")
    for name, (text, out, inputs, lists) in PROCEDURES.items():
        q = procs.add_parser(name, help=text, description=text)
        if out:
            q.add_argument("output", metavar=out)
        if name == "natobs":
            q.add_argument("extended", metavar="EXT.ADS", help="the widened image as one marked state with self-loops")
        if inputs == "+":
            q.add_argument("inputs", metavar="IN.ADS", nargs="+")
        else:
            for metavar in inputs:
                q.add_argument("inputs", metavar=metavar, nargs=1, action="extend")
        if name == "selfloop":
            q.add_argument("events", metavar="EVENT", type=int, nargs="+", help="TCT event labels")
        for list_name, required in lists:
            q.add_argument(
                "event_list", metavar=list_name, nargs=None if required else "?", default="", help=EVENT_LIST_HELP
            )
        q.add_argument("--json", action="store_true", help="print the result as JSON")
        if name in ("sync", "meet", "supcon", "project", "supnorm"):
            q.add_argument(
                "--budget",
                type=_output.positive_number("the budget"),
                default=DEFAULT_BUDGET,
                help=f"largest product to build (default {DEFAULT_BUDGET:,} states)",
            )
        q.set_defaults(func=run)
    p.set_defaults(func=lambda args: _usage(p))


def _usage(p: argparse.ArgumentParser) -> int:
    p.print_help(sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Run one procedure; budget and write failures become diagnostics."""
    handler: Callable = globals()["_" + args.procedure]
    try:
        return handler(args)
    except api.BudgetExceeded as exc:
        raise DiagnosticError(
            Diagnostic("E910", f"{args.procedure}: {exc}", None, "raise --budget, or split the problem")
        ) from None
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise DiagnosticError(_output.write_error(exc, getattr(args, "output", None))) from None


def _read_all(paths: Sequence[str]) -> list[Automaton]:
    """Read every input; report all files' errors together."""
    autos, errors = [], []
    for path in paths:
        try:
            autos.append(api.read_automaton(path, state_map=True))
        except DiagnosticError as exc:
            errors += exc.diagnostics
    if errors:
        raise DiagnosticError(errors)
    return autos


def _summary(g: Automaton) -> dict:
    return {"name": g.name, "states": g.num_states, "transitions": g.num_transitions, "marked": len(g.marked)}


def _save(path: str, g: Automaton) -> None:
    """Write ``g`` as ``path`` (``.gen``: libFAUDES, else ADS), named after its stem."""
    name = Path(path).stem
    if api.is_gen(path):
        api.write_gen(g.renamed(name), path)
    else:
        result = api.write_ads(g.renamed(name), path)
        if result.warnings:
            _output.print_diagnostics(result.warnings)


def _write(args: argparse.Namespace, g: Automaton, more: dict | None = None) -> int:
    """Write ``g`` as ``args.output`` and print its name and size (with
    ``more`` in the JSON)."""
    name = Path(args.output).stem
    _save(args.output, g)
    if args.json:
        _output.print_json({**_summary(g), "name": name, "file": str(args.output), **(more or {})})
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


def _sync(args: argparse.Namespace) -> int:
    return _write(args, api.sync(*_counted(_read_all(args.inputs), args.budget), budget=args.budget))


def _meet(args: argparse.Namespace) -> int:
    return _write(args, api.meet(*_counted(_read_all(args.inputs), args.budget, False), budget=args.budget))


def _supcon(args: argparse.Namespace) -> int:
    plant, spec = _counted(_read_all(args.inputs), args.budget, False)
    _output.print_diagnostics(_supcon_warnings(args.inputs, plant, spec))
    return _write(args, api.supcon(plant, spec, budget=args.budget))


def _supcon_warnings(paths: Sequence[str], plant: Automaton, spec: Automaton) -> list[Diagnostic]:
    """W902 when the spec lacks plant events (supcon disables them), W903 for
    an input that is not trim; as the language's W007 and W008."""
    found = []
    missing = api.missing_events(plant, spec)
    if missing:
        found.append(
            Diagnostic(
                "W902",
                f"{paths[1]} lacks the plant's events {', '.join(map(str, missing))}: the supervisor disables them",
                Span(str(paths[1]), 1, 1),
                f"to leave them free: lookahead tct selfloop SPEC2.ADS {paths[1]} " + " ".join(map(str, missing)),
                severity="warning",
            )
        )
    for path, g in zip(paths, (plant, spec)):
        stuck = api.non_trim_states(g)
        if stuck:
            found.append(
                Diagnostic(
                    "W903",
                    f"{path} is not trim ({stuck:,} of {g.num_states:,} states unreachable or unable to reach "
                    "a marker state)",
                    Span(str(path), 1, 1),
                    "supcon keeps only states that can reach a marker state; "
                    f"lookahead tct trim T.ADS {path} shows what remains",
                    severity="warning",
                )
            )
    return found


def _trim(args: argparse.Namespace) -> int:
    (g,) = _read_all(args.inputs)
    return _write(args, api.trim(g))


def _selfloop(args: argparse.Namespace) -> int:
    (g,) = _read_all(args.inputs)
    bad = [e for e in args.events if not 0 <= e <= MAX_TCT_LABEL]
    if bad:
        raise DiagnosticError(
            Diagnostic("E906", f"event label {bad[0]} out of range", None, f"TCT labels are 0 to {MAX_TCT_LABEL}")
        )
    return _write(args, api.selfloop(g, args.events))


def _allevents(args: argparse.Namespace) -> int:
    (g,) = _read_all(args.inputs)
    return _write(args, api.allevents(g))


def _project(args: argparse.Namespace) -> int:
    (g,) = _read_all(args.inputs)
    return _write(args, api.project(g, _events(args.event_list, g, "NULL"), budget=args.budget))


def _minstate(args: argparse.Namespace) -> int:
    (g,) = _read_all(args.inputs)
    return _write(args, api.minstate(g))


def _complement(args: argparse.Namespace) -> int:
    (g,) = _read_all(args.inputs)
    return _write(args, api.complement(g, _events(args.event_list, g, "EXTRA", known_only=False)))


def _events(text: str, g: Automaton, what: str, known_only: bool = True) -> list[int]:
    """The labels of a comma-separated list of labels or names of ``g``'s
    events (any label in 0..9999 when not ``known_only``)."""
    names = {ev.name: label for label, ev in g.events.items() if ev.name}
    names.update({api.gen_event_name(ev): label for label, ev in g.events.items()})
    labels = []
    for word in (w.strip() for w in text.split(",")):
        if not word:
            continue
        if word.isascii() and word.isdigit() and int(word) <= MAX_TCT_LABEL:
            if known_only and int(word) not in g.events:
                raise _unknown_event(word, g, what)
            labels.append(int(word))
        elif word in names:
            labels.append(names[word])
        else:
            raise _unknown_event(word, g, what)
    return sorted(set(labels))


def _unknown_event(word: str, g: Automaton, what: str) -> DiagnosticError:
    shown = (
        ", ".join(str(ev) if ev.name is None else f"{ev.label} ({ev.name})" for ev in sorted(g.events.values()))
        or "none"
    )
    return DiagnosticError(
        Diagnostic(
            "E919",
            f"{what}: `{_shown(word)}` is not an event of {g.name} (events: {_shown(shown, 200)})",
            None,
            EVENT_LIST_HELP,
        )
    )


def _shown(text: str, width: int = 40) -> str:
    text = "".join(c if c.isprintable() else "?" for c in text)
    return text if len(text) <= width else text[: width - 3] + "..."


def _supnorm(args: argparse.Namespace) -> int:
    spec, plant = _read_all(args.inputs)
    null = _events(args.event_list, api.Automaton("", {**spec.events, **plant.events}, [], None, ()), "NULL")
    return _write(args, api.supnorm(spec, plant, null, budget=args.budget))


def _supreduce(args: argparse.Namespace) -> int:
    plant, sup = _read_all(args.inputs[:2])
    data = api.read_condat(args.inputs[2])
    if data != api.condat(plant, sup):
        raise DiagnosticError(
            Diagnostic(
                "E932",
                f"{args.inputs[2]} is not the control data of {args.inputs[1]} w.r.t. {args.inputs[0]}",
                None,
                f"write it again: lookahead tct condat {args.inputs[2]} {args.inputs[0]} {args.inputs[1]}",
            )
        )
    return _write(args, api.supreduce(plant, sup, data))


def _natobs(args: argparse.Namespace) -> int:
    (g,) = _read_all(args.inputs)
    observed, image = api.natobs(g, _events(args.event_list, g, "IMAGE"))
    extended = api.Automaton("", {e: g.events[e] for e in image}, [{e: 0 for e in image}], 0, [0])
    _save(args.extended, extended)
    return _write(args, observed, {"image": image, "extended": str(args.extended)})


def _condat(args: argparse.Namespace) -> int:
    plant, sup = _read_all(args.inputs)
    data = api.condat(plant, sup)
    controllable = api.is_controllable(plant, sup)
    name = Path(args.output).stem
    Path(args.output).write_text(api.condat_text(name, sup.name, plant.name, data, controllable), encoding="utf-8")
    if args.json:
        _output.print_json(
            {"name": name, "controllable": controllable, "disabled": {str(s): e for s, e in data.items()}}
        )
    else:
        print(
            f"{name}: {sup.name} is {'controllable' if controllable else 'NOT controllable'}; "
            f"disabling at {len(data)} state{'s' * (len(data) != 1)}"
        )
    return 0


def _answer(args: argparse.Namespace, question: str, yes: bool, words: tuple[str, str]) -> int:
    if args.json:
        _output.print_json({question: yes})
    else:
        print(words[0] if yes else words[1])
    return 0 if yes else 1


def _nonconflict(args: argparse.Namespace) -> int:
    a, b = _read_all(args.inputs)
    return _answer(
        args,
        "nonconflicting",
        api.nonconflict(a, b),
        (f"{a.name} and {b.name} are nonconflicting", f"{a.name} and {b.name} are conflicting"),
    )


def _isomorph(args: argparse.Namespace) -> int:
    a, b = _read_all(args.inputs)
    return _answer(
        args,
        "isomorphic",
        api.isomorph(a, b),
        (f"{a.name} and {b.name} are isomorphic", f"{a.name} and {b.name} are not isomorphic"),
    )


def _dot(args: argparse.Namespace) -> int:
    (g,) = _read_all(args.inputs)
    api.write_dot(g, args.output)
    if args.json:
        _output.print_json({**_summary(g), "file": str(args.output)})
    else:
        print(f"{Path(args.output)}: {g.name} ({g.num_states},{g.num_transitions})")
    return 0


def _info(args: argparse.Namespace) -> int:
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
