"""``lookahead build FILE -o DIR [--format dot,ads,gen,json] [--budget N]``.

For a warehouse spec: ``ROBOT1`` .. ``ROBOTn``, ``PLANT``, ``SPEC`` and
``SUPER`` in every chosen format, each with its state map ``NAME.json``
beside it (ADS state number -> cells; ADS puts the initial state first, and
every automaton here already has initial state 0).  For a generic spec: one
file per named automaton, with ``NAME.json`` mapping numbers to state names.
The plant and supervisor are skipped over the state budget, with a warning.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Callable

from .. import api
from ..automata.automaton import Automaton
from ..semantics.model import Model
from . import _output
from .progress import ProgressBar
from .synth import _positive, evaluate_named

# format -> file suffix; the writers are looked up in _writer().
SUFFIX = {"ads": ".ADS", "dot": ".dot", "gen": ".gen", "json": ".automaton.json"}
DEFAULT_FORMATS = "ads,dot"


def register(subparsers) -> None:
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
    p.add_argument("--budget", type=_positive, default=api.DEFAULT_BUDGET, metavar="N",
                   help=f"skip a plant or supervisor above N states (default {api.DEFAULT_BUDGET:,})")
    p.set_defaults(func=run)


def _formats(text: str) -> list[str]:
    import argparse

    chosen = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in chosen if f not in SUFFIX]
    if bad or not chosen:
        raise argparse.ArgumentTypeError(
            f"unknown format {', '.join(bad) or '(none)'} (choose from {', '.join(SUFFIX)})"
        )
    return sorted(set(chosen), key=list(SUFFIX).index)


def _writer(fmt: str) -> Callable[[Automaton], str]:
    """The text writer of one format."""
    if fmt == "json":
        return api.automaton_json
    if fmt == "ads":
        return api.write_ads
    if fmt == "dot":
        return api.write_dot
    return api.write_gen


def build_files(model: Model, formats: list[str], budget: int, bar: ProgressBar | None = None):
    """``(files, warnings)``: file name -> text for everything to write."""
    files: dict[str, str] = {}
    warnings = []
    named: dict[str, Automaton] = {}
    maps: dict[str, list] = {}
    if model.warehouse is not None and model.robots:
        compiled = api.compile_warehouse(model, budget, progress=bar.update if bar else None)
        warnings += compiled.diagnostics
        named.update(compiled.automata())
        maps.update(api.state_cells(compiled))
    if model.automata or model.compositions:
        for name, g in evaluate_named(model).items():
            named[name] = g
            maps[name] = [g.label_of(s) for s in range(g.num_states)]
    for name, g in sorted(named.items()):
        for fmt in formats:
            files[name + SUFFIX[fmt]] = _writer(fmt)(g)
        files[name + ".json"] = api.state_map_json(dict(enumerate(maps[name])))
    return files, warnings


def run(args) -> int:
    model = api.load(args.file)
    with ProgressBar() as bar:
        files, warnings = build_files(model, args.format, args.budget, bar)
    if warnings:
        _output.print_diagnostics(warnings)
    out = Path(args.output)
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            (out / name).write_text(text, encoding="utf-8")
    except OSError as exc:
        print(f"lookahead build: error: cannot write to {out}: {exc.strerror}", file=sys.stderr)
        return 2
    print(f"wrote {len(files)} files to {out}: {', '.join(sorted(files))}")
    return 0
