"""``lookahead build FILE -o DIR [--format dot,ads,gen,json] [--budget N]``.

For a warehouse spec: ``ROBOT1`` .. ``ROBOTn``, ``PLANT``, ``SPEC`` and
``SUPER`` in every chosen format, each with its state map ``NAME.json``
beside it (ADS state number -> cells; ADS puts the initial state first, and
every automaton here already has initial state 0).  For a generic spec: one
file per named automaton, with ``NAME.json`` mapping numbers to state names.
The plant and supervisor are skipped over the state budget, with a warning.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from ..automata.automaton import Automaton
from ..diagnostics import Diagnostic
from ..formats.ads import tct_order, write_state_map
from ..semantics.model import Model
from . import _output
from .progress import ProgressBar
from .synth import add_budget, evaluate_named

if TYPE_CHECKING:
    from .. import api
else:  # imported on first use: building the parser stays cheap
    from ._api import api

# format -> file suffix (the writers: _write).
SUFFIX = {"ads": ".ADS", "dot": ".dot", "gen": ".gen", "json": ".automaton.json"}
DEFAULT_FORMATS = "ads,dot"


def register(subparsers: _output.Subparsers) -> None:
    p = subparsers.add_parser(
        "build",
        help="write the automata as TCT ADS, DOT, libFAUDES .gen and JSON files",
        description="Write the robot models, plant, spec and offline supervisor (or every "
        "named automaton) with a state map beside each.",
    )
    p.add_argument("file", metavar="FILE", help="a .des spec")
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="directory to write to")
    p.add_argument(
        "--format",
        default=DEFAULT_FORMATS,
        type=_formats,
        metavar="LIST",
        help=f"comma-separated: {', '.join(SUFFIX)} (default {DEFAULT_FORMATS})",
    )
    add_budget(p)
    p.set_defaults(func=run)


def _formats(text: str) -> list[str]:
    chosen = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in chosen if f not in SUFFIX]
    if bad or not chosen:
        raise argparse.ArgumentTypeError(
            f"unknown format {', '.join(bad) or '(none)'} (choose from {', '.join(SUFFIX)})"
        )
    return sorted(set(chosen), key=list(SUFFIX).index)


def _write(fmt: str, g: Automaton, path: Path) -> list:
    """Write ``g`` in one format; returns the warnings the writer gave."""
    if fmt == "ads":
        return list(api.write_ads(g, path).warnings)
    if fmt == "json":
        path.write_text(api.automaton_json(g), encoding="utf-8")
    elif fmt == "dot":
        api.write_dot(g, path)
    else:
        api.write_gen(g, path)
    return []


def build_automata(
    model: Model, budget: int, bar: ProgressBar | None = None
) -> tuple[dict[str, Automaton], list[Diagnostic]]:
    """``(automata, warnings)``: every automaton to write, by file name.

    Warehouse automata are relabelled with their cells (a cell per robot
    state, a tuple of cells per product state), so every state map and
    picture names cells."""
    named: dict[str, Automaton] = {}
    warnings: list[Diagnostic] = []
    if model.warehouse is not None and model.robots:
        compiled = api.compile_warehouse(model, budget, progress=bar.tick if bar else None)
        warnings += compiled.diagnostics
        cells = api.state_cells(compiled)
        for name, g in compiled.automata().items():
            named[name] = api.Automaton(name, g.events, g.delta, g.initial, g.marked, cells[name])
    if model.automata or model.compositions:
        named.update(evaluate_named(model, warnings))
    return named, warnings


def write_all(named: dict[str, Automaton], formats: list[str], out: Path) -> tuple[list[str], list]:
    """Write every automaton in every format with ``NAME.json`` beside it."""
    out.mkdir(parents=True, exist_ok=True)
    written, warnings = [], []
    for name, g in sorted(named.items()):
        for fmt in formats:
            path = out / (name + SUFFIX[fmt])
            warnings += _write(fmt, g, path)
            written.append(path.name)
        if "ads" not in formats:
            states = {i: g.label_of(s) for i, s in enumerate(tct_order(g))}
            write_state_map(out / (name + ".json"), name, states, g, {l: l for l in sorted(g.events)})
        written.append(name + ".json")
    return written, warnings


def run(args: argparse.Namespace) -> int:
    model = api.load(args.file)
    with ProgressBar() as bar:
        named, warnings = build_automata(model, args.budget, bar)
    out = Path(args.output)
    written, more = write_all(named, args.format, out)  # OSError: E901 (cli/__init__.py)
    if warnings or more:
        _output.print_diagnostics(warnings + more)
    print(f"wrote {len(written)} files to {out}: {', '.join(sorted(written))}")
    return 0
