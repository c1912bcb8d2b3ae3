"""The public Python API, for notebooks and scripts; the CLI uses it too.

Each stage contributes its entry points in its own section below; everything
not listed in ``__all__`` is internal.
"""

from __future__ import annotations

from typing import Any, Sequence

from .automata.automaton import Automaton, Event
from .diagnostics import Diagnostic, DiagnosticError

__all__ = ["Automaton", "Event", "Diagnostic", "DiagnosticError"]

# --- automata kernel (sync, supcon, truncate, ...) --------------------------
# TCT's procedures on Automaton objects; see docs/kernel.md.

from .automata import (  # noqa: E402
    BudgetExceeded,
    Truncation,
    allevents,
    complement,
    condat,
    coreachable,
    is_controllable,
    is_nonblocking,
    isomorph,
    meet,
    minstate,
    missing_events,
    natobs,
    non_trim_states,
    nonconflict,
    observer_violation,
    parity_renumbering,
    product_size,
    project,
    reachable,
    relabel,
    selfloop,
    subautomaton,
    supcon,
    supnorm,
    supreduce,
    sync,
    trim,
    truncate,
)

__all__ += [
    "BudgetExceeded",
    "Truncation",
    "allevents",
    "complement",
    "condat",
    "coreachable",
    "is_controllable",
    "is_nonblocking",
    "isomorph",
    "meet",
    "minstate",
    "missing_events",
    "natobs",
    "non_trim_states",
    "nonconflict",
    "observer_violation",
    "parity_renumbering",
    "project",
    "product_size",
    "reachable",
    "relabel",
    "selfloop",
    "subautomaton",
    "supcon",
    "supnorm",
    "supreduce",
    "sync",
    "trim",
    "truncate",
]


# --- files: TCT ADS, libFAUDES .gen, DOT -----------------------------------
# read_ads(path) -> Automaton (tolerant; DiagnosticError E901-E907 on bad input);
# read_gen(path) (E901, E921-E925); read_automaton(path) by the suffix;
# write_ads(g, path) -> AdsExport (path, state map, event map, warnings), writes
# NAME.json beside; write_gen(g, path) for libFAUDES; write_dot(g, path).

from .export.dot import dot_text, write_dot  # noqa: E402
from .formats import (  # noqa: E402
    AdsExport,
    ads_text,
    condat_text,
    gen_event_name,
    gen_text,
    is_gen,
    parse_ads,
    parse_gen,
    read_ads,
    read_automaton,
    read_condat,
    read_gen,
    write_ads,
    write_gen,
)

__all__ += [
    "AdsExport",
    "ads_text",
    "parse_ads",
    "read_ads",
    "write_ads",
    "dot_text",
    "write_dot",
    "gen_event_name",
    "gen_text",
    "is_gen",
    "parse_gen",
    "read_gen",
    "read_automaton",
    "read_condat",
    "condat_text",
    "write_gen",
]


# --- language: load, check, format ------------------------------------------
# load(path) -> Model (DiagnosticError with every error); load_text(text, file);
# check(path) -> (Model | None, diagnostics incl. warnings); format_text(text,
# file) -> canonical text; evaluate(model) -> {name: Automaton} for the file's
# automata and compositions. See docs/language.md.

from .semantics import check, load, load_text  # noqa: E402
from .semantics.evaluate import evaluate  # noqa: E402
from .semantics.model import Model  # noqa: E402
from .syntax import format_text  # noqa: E402

__all__ += ["Model", "check", "load", "load_text", "format_text", "evaluate"]


# --- other formats: MovingAI grid benchmarks ---------------------------------
# import_movingai(map, scen, robots=None, crop=None) -> Imported (.model, the
# agents kept, ...); movingai_spec(imported) -> the .des text. See docs/movingai.md.

from .importers import Crop, Imported, ImportOptionError, movingai_model, movingai_spec  # noqa: E402
from .importers import read_map as read_movingai_map  # noqa: E402
from .importers import read_scenario as read_movingai_scenario  # noqa: E402


def import_movingai(
    map_path: str, scen_path: str, robots: int | None = None, crop: Crop | None = None, lanes: bool = False
) -> Imported:
    """The warehouse model of a MovingAI map and scenario (DiagnosticError for
    a bad file, ImportOptionError for options that do not fit it); ``lanes``:
    every corridor one cell wide one-way, as ``--lanes``."""
    grid = read_movingai_map(map_path)
    agents = read_movingai_scenario(scen_path, grid)
    return movingai_model(grid, agents, robots=robots, crop=crop, scenario=scen_path, lanes=lanes)


__all__ += [
    "Crop",
    "Imported",
    "ImportOptionError",
    "import_movingai",
    "movingai_model",
    "movingai_spec",
    "read_movingai_map",
    "read_movingai_scenario",
]


# --- warehouse compiler: robot models, plant, spec, offline supervisor ------

# JSON automata (written by ``lookahead build --format json``).
from .export.automaton_json import automaton_from_json, automaton_json  # noqa: E402
from .warehouse.plant import (  # noqa: E402
    DEFAULT_BUDGET,
    Compiled,
    compile_warehouse,
    mutex_spec,
    plant_of,
    state_cells,
)
from .warehouse.robots import RobotModel, resume_model, robot_model, robot_models  # noqa: E402

__all__ += [
    "automaton_from_json",
    "automaton_json",
    "DEFAULT_BUDGET",
    "Compiled",
    "RobotModel",
    "compile_warehouse",
    "mutex_spec",
    "plant_of",
    "resume_model",
    "robot_model",
    "robot_models",
    "state_cells",
]


# --- online supervisor: step, run -------------------------------------------

from .online import (  # noqa: E402
    ChungBaseline,
    Completion,
    Decision,
    OnlineSupervisor,
    Run,
    Settings,
    Step,
    Trace,
    TraceBuilder,
    run_model,
    run_supervisor,
    trace_text,
)
from .online.robot import Placement  # noqa: E402


def run(
    model: Model,
    at: Sequence[Placement] | None = None,
    steps: int | None = None,
    seed: int | None = None,
    **overrides: Any,
) -> Run:
    """Run the online supervisor on ``model``; see :func:`lookahead_dsl.online.run_model`."""
    return run_model(model, at=at, steps=steps, seed=seed, **overrides)


__all__ += [
    "ChungBaseline",
    "Completion",
    "Decision",
    "OnlineSupervisor",
    "Run",
    "Settings",
    "Step",
    "Trace",
    "TraceBuilder",
    "run",
    "run_model",
    "run_supervisor",
    "trace_text",
]


# --- pictures: render automata, the grid, replays ---------------------------

from .export.grid import grid_dot  # noqa: E402
from .export.render import RenderError, render_automaton, render_grid  # noqa: E402

__all__ += ["RenderError", "grid_dot", "render_automaton", "render_grid"]

from .export.replay_render import render_replay  # noqa: E402
from .export.trace_read import read_trace  # noqa: E402

__all__ += ["render_replay", "read_trace"]

# In Jupyter an Automaton, a RobotModel, a Compiled warehouse (its grid) and a
# Run (its replay) show themselves as pictures; see docs/python.md.
from .export import display as _display  # noqa: E402

_display.install()


# --- firmware ----------------------------------------------------------------
# generate_firmware(model, out_dir, transport=None, host=None, port=None,
# token=None) -> [Path]: DIR/robotK/main.py (EV3 MicroPython v2.0) and
# README.md per robot; docs/firmware.md, protocol in docs/protocol.md.

from .codegen import generate_firmware  # noqa: E402

__all__ += ["generate_firmware"]


# --- host --------------------------------------------------------------------
# serve(model, options, log=, resume=, view_port=) -> ServeResult (a coroutine: the
# permit server, docs/host.md); Fleet: the host's decisions without a network;
# read_journal(path): the records of a run log.

from .host import Fleet, Permit, PermitServer, ServeResult, ServerOptions, read_journal, serve  # noqa: E402

__all__ += ["Fleet", "Permit", "PermitServer", "ServeResult", "ServerOptions", "read_journal", "serve"]
