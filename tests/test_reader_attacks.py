"""Hostile files for every reader: `check` and `include`, `tct`, `render --replay`.

Each attack runs the command in a child process and asserts what a user
must see: exit 1, a diagnostic with a position (or, for a file named on the
command line, one that names it), no traceback, and a bound on the child's
peak memory, read from the kernel's accounting of that one child
(``os.wait4``), never from the clock.  The timeout only stops a hang.
The limits are the documented ones: files of at most 16 MiB, includes 64
deep, 100,000 tokens, 1,000,000 cells a list, 9 digits a number, grids of at
most 65,536 cells, names quoted up to 80 characters.
"""

from __future__ import annotations

import json
import os
import re
import sys
from pathlib import Path

import pytest
from child_usage import Child, measured
from conftest import ROOT
from limit_specs import ads, consts, crossing_robot, crossing_robots, doubling, random_fleets

SPEC = ROOT / "specs" / "paper_case_study.des"
TRACE = ROOT / "tests" / "cases" / "online" / "paper_smallest.trace.json"
POSITIONED = re.compile(r"^(\S+):(\d+):(\d+): error\[(E\d{3})\]: ", re.M)
UNPOSITIONED = re.compile(r"^error\[(E\d{3})\]: ", re.M)
CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")
MB = 1024  # ru_maxrss is in KiB on Linux


def lookahead(*args, cwd: Path = ROOT, timeout: float = 600) -> Child:
    return measured([sys.executable, "-m", "lookahead_dsl", *map(str, args)], cwd, timeout)


def python(code: str, *args) -> Child:
    return measured([sys.executable, "-c", code, *map(str, args)])


def refused(child: Child, code: str, max_mb: int, where: str | None = None) -> re.Match:
    """Exit 1 with ``code`` at a position (in file ``where``, if given), within ``max_mb``."""
    assert child.returncode == 1, child.stderr[-3000:]
    assert "Traceback" not in child.stderr, child.stderr[-3000:]
    assert not CONTROL.search(child.stderr), "control characters reach the terminal"
    found = POSITIONED.search(child.stderr)
    assert found and found.group(4) == code, child.stderr[:3000]
    if where is not None:
        assert found.group(1).endswith(where), found.group(0)
    assert len(child.stderr) < 20_000, f"{len(child.stderr):,} characters of diagnostics"
    assert child.peak_kib < max_mb * MB, f"peak {child.peak_kib // MB} MB, bound {max_mb} MB"
    return found


def spec_with(tmp_path: Path, text: str, name: str = "attack.des") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# --- files that are no files ---------------------------------------------------------


def _fifo(tmp_path: Path) -> Path:
    path = tmp_path / "pipe.des"
    os.mkfifo(path)
    return path


def _sparse(tmp_path: Path) -> Path:
    path = tmp_path / "sparse.des"
    with open(path, "wb") as f:
        f.truncate(16 * 1024 * 1024 + 1)  # one byte over the limit, no disk used
    return path


NOT_FILES = {
    "/dev/zero": lambda tmp: Path("/dev/zero"),
    "/dev/urandom": lambda tmp: Path("/dev/urandom"),
    "a FIFO": _fifo,
    "a directory": lambda tmp: tmp,
    "a sparse file over 16 MiB": _sparse,
}
WHY = {
    "/dev/zero": "character device",
    "/dev/urandom": "character device",
    "a FIFO": "FIFO",
    "a directory": "directory",
    "a sparse file over 16 MiB": "larger than 16 MiB",
}


@pytest.mark.parametrize("kind", sorted(NOT_FILES))
def test_an_include_of_what_is_no_spec_file_is_refused(kind, tmp_path):
    target = NOT_FILES[kind](tmp_path)
    spec = spec_with(tmp_path, f'const A = 1\ninclude "{target}"\n')
    child = lookahead("check", spec, timeout=120)
    found = refused(child, "E101", 120, "attack.des")
    assert found.group(2) == "2" and WHY[kind] in child.stderr


@pytest.mark.parametrize("kind", sorted(NOT_FILES))
def test_an_ads_file_that_is_no_file_is_refused(kind, tmp_path):
    child = lookahead("tct", "info", NOT_FILES[kind](tmp_path), timeout=120)
    assert child.returncode == 1 and "Traceback" not in child.stderr
    assert UNPOSITIONED.search(child.stderr).group(1) == "E901" and WHY[kind] in child.stderr
    assert child.peak_kib < 120 * MB


@pytest.mark.parametrize("kind", sorted(NOT_FILES))
def test_a_trace_that_is_no_file_is_refused(kind, tmp_path):
    child = lookahead("render", SPEC, "--replay", NOT_FILES[kind](tmp_path), "-o", tmp_path / "r.html", timeout=120)
    assert child.returncode == 1 and "Traceback" not in child.stderr
    assert UNPOSITIONED.search(child.stderr).group(1) == "E901" and WHY[kind] in child.stderr
    assert child.peak_kib < 150 * MB and not (tmp_path / "r.html").exists()


def test_a_spec_of_exactly_16_mib_is_read(tmp_path):
    head = "const A = 1\n# "
    spec = spec_with(tmp_path, head + "x" * (16 * 1024 * 1024 - len(head) - 1) + "\n")
    assert spec.stat().st_size == 16 * 1024 * 1024
    child = lookahead("check", spec)
    assert child.returncode == 0, child.stderr[-2000:]
    assert child.peak_kib < 400 * MB


# --- includes, constants, numbers, names -----------------------------------------------------


def test_a_chain_of_500_includes_stops_at_64(tmp_path):
    for i in range(500):
        spec_with(tmp_path, f'include "f{i + 1}.des"\n' if i < 499 else "const END = 1\n", f"f{i}.des")
    child = lookahead("check", tmp_path / "f0.des")
    refused(child, "E115", 200, "f64.des")
    assert "f65.des` is not read" in child.stderr and "more than 64 deep" in child.stderr


def test_an_include_loop_through_a_symbolic_link_is_a_cycle(tmp_path):
    (tmp_path / "again").symlink_to(".")
    spec_with(tmp_path, 'include "again/down.des"\n', "down.des")
    refused(lookahead("check", tmp_path / "down.des"), "E103", 150)


def test_constants_that_double_40_times_are_refused_small(tmp_path):
    spec = spec_with(tmp_path, doubling(40))
    child = lookahead("check", spec)
    found = refused(child, "E116", 250)
    assert found.group(2) == "20"  # L19 = 2^20 cells: the first over 1,000,000
    assert child.stderr.count("error[") == 1  # the constants built on it say nothing more


def test_a_5000_digit_number_is_refused(tmp_path):
    spec = spec_with(tmp_path, "const X = " + "9" * 5000 + "\n")
    found = refused(lookahead("check", spec), "E006", 120)
    assert found.group(2) == "1" and found.group(3) == "11"


def test_a_50_mb_identifier_file_is_refused_by_its_size(tmp_path):
    spec = spec_with(tmp_path, "const X = " + "a" * 50_000_000 + "\n")
    child = lookahead("check", spec)
    assert child.returncode == 1 and "larger than 16 MiB" in child.stderr and len(child.stderr) < 1000
    assert child.peak_kib < 120 * MB


def test_a_15_mib_identifier_is_quoted_in_80_characters(tmp_path):
    name = "a" * (15 * 1024 * 1024)
    spec = spec_with(tmp_path, f"const X = {name}\n")
    child = lookahead("check", spec)
    refused(child, "E104", 600)
    quoted = re.findall(r"`([a…]+)`", child.stderr)
    assert quoted and max(len(q) for q in quoted) == 80 and "…" in quoted[0]


def test_a_50_mb_identifier_through_the_api_gives_a_small_diagnostic():
    code = (
        "import sys; from lookahead_dsl.semantics import check_text\n"
        "model, ds = check_text('const X = ' + 'b' * 50_000_000 + '\\n', 'big.des')\n"
        "print(max(len(d.render()) for d in ds), [d.code for d in ds])\n"
    )
    child = python(code)
    assert child.returncode == 0, child.stderr[-2000:]
    longest, codes = child.stdout.split(" ", 1)
    assert int(longest) < 400 and "E104" in codes
    assert child.peak_kib < 800 * MB


def test_200000_consts_are_refused_past_the_token_limit(tmp_path):
    spec = spec_with(tmp_path, consts(200_000))
    found = refused(lookahead("check", spec), "E007", 250)
    assert found.group(2) == "25001"  # 4 tokens a line: the 100,001st token


def test_many_diagnostics_split_their_source_once():
    """20,000 duplicate constants (inside the token limit): every diagnostic
    quotes the file, which is split into lines once, not once each."""
    from lookahead_dsl.diagnostics import _lines
    from lookahead_dsl.semantics import check_text

    text = consts(20_000, "X")
    _, diagnostics = check_text(text, "dup.des")
    _lines.cache_clear()
    rendered = [d.render(text) for d in diagnostics]
    assert len(rendered) == 19_999 and all("error[E105]" in r for r in rendered)
    assert _lines.cache_info().misses == 1


def test_unknown_names_ask_for_a_bounded_number_of_suggestions():
    from lookahead_dsl import diagnostics
    from lookahead_dsl.semantics import check_text

    calls = []
    original = diagnostics.difflib.get_close_matches
    diagnostics.difflib.get_close_matches = lambda *a, **k: calls.append(1) or original(*a, **k)
    try:
        _, found = check_text("".join(f"const C{i} = U{i}\n" for i in range(5_000)), "unknown.des")
    finally:
        diagnostics.difflib.get_close_matches = original
    assert sum(d.code == "E104" for d in found) == 5_000
    assert len(calls) <= 100


# --- the grid -----------------------------------------------------------------------------------


def test_a_grid_at_the_limit_is_checked_within_1_gib(tmp_path):
    child = lookahead("check", spec_with(tmp_path, crossing_robot(256, 256)))
    assert child.returncode == 0, child.stderr[-2000:]
    assert "256x256 grid" in child.stdout
    assert child.peak_kib < 1024 * MB


def test_a_grid_just_over_the_limit_is_refused(tmp_path):
    child = lookahead("check", spec_with(tmp_path, crossing_robot(257, 256)))
    found = refused(child, "E305", 120)
    assert "65,792 cells" in found.group(0) + child.stderr


def test_a_slack_search_with_long_paths_stays_small(tmp_path):
    """One slack-4 leg across a 64 x 64 grid is inside the path limit (one
    leg at the search's 200,000 states); its search stops at its own limit."""
    spec = spec_with(tmp_path, "warehouse { grid 64 x 64 }\nrobot 1 { start 1  goal 4096 }\nlookahead 3 slack 4\n")
    refused(lookahead("check", spec), "E452", 700)


# --- the robots' path work ------------------------------------------------------------------------


def test_a_fleet_past_the_path_limit_is_refused_before_any_model_is_built(tmp_path, monkeypatch, capsys):
    """Eight robots that cross a 256 x 256 grid search 1,028,160 cells: E309 at
    the eighth, and no robot model is built (one alone takes 150 MB)."""
    spec = spec_with(tmp_path, crossing_robots(256, 256, 8))
    child = lookahead("check", spec)
    found = refused(child, "E309", 140)
    assert found and "more than 1,000,000 cells (1,028,160 by robot 8, of 8 robots)" in child.stderr
    assert "help: a spec may search at most 1,000,000 cells" in child.stderr
    built: list[int] = []
    monkeypatch.setattr("lookahead_dsl.cli.check.robot_model", lambda model, robot: built.append(robot.id))
    from lookahead_dsl.cli import main

    assert main(["check", str(spec)]) == 1 and built == []
    assert "error[E309]" in capsys.readouterr().err


def test_every_command_that_loads_a_spec_refuses_it(tmp_path):
    from lookahead_dsl.diagnostics import DiagnosticError
    from lookahead_dsl.semantics import load

    spec = spec_with(tmp_path, crossing_robots(256, 256, 8))
    with pytest.raises(DiagnosticError) as exc:
        load(str(spec))
    assert [d.code for d in exc.value.diagnostics] == ["E309"]


def test_seven_robots_just_inside_the_path_limit_are_checked(tmp_path):
    child = lookahead("check", spec_with(tmp_path, crossing_robots(256, 256, 7)))
    assert child.returncode == 0, child.stderr[-2000:]
    assert child.peak_kib < 1024 * MB


def test_the_movingai_fleet_is_inside_the_path_limit():
    """The 1,000 agents of the MovingAI warehouse (fleet size) load, with room."""
    from lookahead_dsl.importers import movingai_model, read_map, read_scenario
    from lookahead_dsl.semantics.report import Report
    from lookahead_dsl.semantics.work import MAX_PATH_CELLS, check_path_work

    data = ROOT / "benchmarks" / "data"
    grid = read_map(str(data / "warehouse-10-20-10-2-1.map"))
    fleet = movingai_model(grid, read_scenario(str(data / "warehouse-10-20-10-2-1-random-1.scen"), grid)).model
    report = Report()
    count = check_path_work(fleet, report)
    assert len(fleet.robots) == 1000 and not report.sorted()
    assert 500_000 < count < 0.7 * MAX_PATH_CELLS


def test_the_path_count_follows_the_searches_the_models_make(monkeypatch):
    """On random warehouses (tasks with and without items, several a robot):
    the legs counted are the searches the robot models make, in order; the
    count holds every cell of every shortest-path DAG (two breadth-first
    searches in networkx, independently) and every state of the models."""
    from lookahead_dsl.semantics.report import Report
    from lookahead_dsl.semantics.work import check_path_work, depths_toward
    from lookahead_dsl.warehouse import free_grid, robot_models
    from lookahead_dsl.warehouse.grid import grid_graph, shortest_path_dag

    searched: list[tuple[int, int]] = []
    real = free_grid.FreeGrid.shortest_paths
    monkeypatch.setattr(
        free_grid.FreeGrid, "shortest_paths", lambda self, s, t: searched.append((s, t)) or real(self, s, t)
    )
    counted: list[tuple[int, int]] = []
    monkeypatch.setattr(
        "lookahead_dsl.semantics.work.depths_toward",
        lambda grid, s, t: counted.append((s, t)) or depths_toward(grid, s, t),
    )
    specs = 0
    for model in random_fleets(seed=11, count=40):
        searched.clear(), counted.clear()
        count = check_path_work(model, Report())
        models = robot_models(model)
        assert counted == searched and counted
        graph = grid_graph(model.warehouse)
        dag_cells = 0
        for s, t in counted:
            dag = shortest_path_dag(graph, s, t)
            assert dag is not None
            dag_cells += dag.number_of_nodes()
        assert dag_cells <= count
        assert sum(len(m.cells) for m in models) <= count + sum(3 * len(r.tasks) + 2 for r in model.robots)
        specs += 1
    assert specs == 40


@pytest.mark.parametrize("slack", [0, 2, 3, 4, 5])
def test_slack_states_bound_what_the_slack_search_makes(slack):
    """The count of a slack leg is at least the states its search explores
    (or the search's limit, where the search gives up)."""
    from lookahead_dsl.semantics.work import SLACK_NODE_LIMIT, FlatMoves, slack_states
    from lookahead_dsl.warehouse.grid import distances_to, grid_graph
    from lookahead_dsl.warehouse.paths import NoPath, _explore

    legs = 0
    for model in random_fleets(seed=slack, count=25):
        w = model.warehouse
        graph, moves = grid_graph(w), FlatMoves.of(w, w.walls())
        for task in (r.tasks[0] for r in model.robots):
            if task.start == task.goal:
                continue
            counted = slack_states(moves, task.start, task.goal, slack)
            dist = distances_to(graph, task.goal)
            try:
                _, edges, _ = _explore(graph, dist, task.start, task.goal, dist[task.start] + slack, None, slack >= 4)
            except NoPath:
                assert counted == SLACK_NODE_LIMIT
                continue
            assert len(edges) - 1 <= counted  # the search's states but the target's
            legs += 1
    assert legs > 30


# --- tct ------------------------------------------------------------------------------------------


def test_a_huge_tct_sync_is_refused_before_it_is_built(tmp_path):
    (tmp_path / "A.ADS").write_text(ads("A", 2000, [11, 13, 15], 1))
    (tmp_path / "B.ADS").write_text(ads("B", 2000, [21, 23, 25], 2))
    assert 60_000 < (tmp_path / "A.ADS").stat().st_size < 80_000  # the 72 KB files of the report
    child = lookahead("tct", "sync", tmp_path / "OUT.ADS", tmp_path / "A.ADS", tmp_path / "B.ADS")
    assert child.returncode == 1 and "error[E910]" in child.stderr and "Traceback" not in child.stderr
    assert not (tmp_path / "OUT.ADS").exists()
    assert child.peak_kib < 400 * MB


def test_an_ads_file_of_garbage_stops_after_100_errors(tmp_path):
    path = tmp_path / "G.ADS"
    path.write_text("G\nState size:\n3\nTransitions:\n" + "x y z\n" * 1_000_000)
    child = lookahead("tct", "info", path)
    refused(child, "E904", 300, "G.ADS")
    assert child.stderr.count("error[E904]") == 100 and "reading stopped after 100 errors" in child.stderr


@pytest.mark.parametrize("depth", [450, 5000])
def test_a_deeply_nested_state_map_is_ignored(depth, tmp_path):
    (tmp_path / "M.ADS").write_text("M\nState size:\n2\nMarker states:\n0\nTransitions:\n0 11 1\n")
    nested = "[" * depth + "0" + "]" * depth
    (tmp_path / "M.json").write_text('{"name": "M", "states": {"0": ' + nested + ', "1": 1}}')
    child = lookahead("tct", "sync", tmp_path / "OUT.ADS", tmp_path / "M.ADS", tmp_path / "M.ADS")
    assert child.returncode == 0 and "Traceback" not in child.stderr, child.stderr[-2000:]
    labels = json.loads((tmp_path / "OUT.json").read_text())["states"]
    assert labels["0"] == [0, 0]  # the map did not fit: the states keep their numbers


# --- replay traces ----------------------------------------------------------------------------


def _trace(changes: dict | None = None) -> dict:
    trace = json.loads(TRACE.read_text())
    for (i, key), value in (changes or {}).items():
        (trace if i is None else trace["steps"][i])[key] = value
    return trace


HOSTILE = {
    "script in supervisor_states": ({(3, "supervisor_states"): "<script>alert(1)</script>"}, "E913"),
    "img onerror in fired": ({(5, "fired"): '<img src=x onerror="alert(1)">'}, "E913"),
    "a cell as text": ({(2, "state"): ["<b>", 0, 0]}, "E913"),
    "a boolean for a count": ({(None, "events_fired"): True}, "E913"),
    "a list of lists for the robots": ({(None, "robots"): [[1], [2], [3]]}, "E913"),
    "a huge event number": ({(4, "enabled"): [10**30]}, "E913"),
    "a robot of another spec": ({(6, "robots"): [1, 2, 7]}, "E914"),
    "an unknown outcome": ({(None, "outcome"): "<svg onload=alert(1)>"}, "E913"),
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_a_hostile_trace_is_refused_at_the_bad_field(name, tmp_path):
    changes, code = HOSTILE[name]
    path = tmp_path / "trace.json"
    path.write_text(json.dumps(_trace(changes), indent=1), encoding="utf-8")
    child = lookahead("render", SPEC, "--replay", path, "-o", tmp_path / "r.html")
    found = refused(child, code, 250, "trace.json")
    line = path.read_text().splitlines()[int(found.group(2)) - 1]
    key = next(iter(changes))[1]
    assert f'"{key}"' in line or line.strip().startswith(("[", "<", '"<', "1", "7", "True", "true")), line
    assert not (tmp_path / "r.html").exists()


def test_strings_that_are_allowed_reach_the_page_escaped(tmp_path):
    evil = "</script><script>alert(1)</script><img src=x onerror=alert(2)>\x1b[31m"
    trace = _trace({(None, "outcome"): "blocked", (None, "reason"): evil})
    trace["settings"]["note"] = evil
    trace["steps"][0]["note"] = evil
    path = tmp_path / "trace.json"
    path.write_text(json.dumps(trace), encoding="utf-8")
    _page_escapes(path, tmp_path / "r.html")


def _page_escapes(trace: Path, out: Path) -> None:
    """The replay of ``trace`` renders with its strings escaped."""
    child = lookahead("render", SPEC, "--replay", trace, "-o", out)
    assert child.returncode == 0, child.stderr[-2000:]
    page = out.read_text(encoding="utf-8")
    assert page.count("<script") == 2  # the page's own data and code
    assert "<img" not in page and "alert(1)</script>" not in page and "&lt;img src=x" in page


def test_a_deeply_nested_trace_is_refused(tmp_path):
    path = tmp_path / "deep.json"
    path.write_text('{"steps": ' + "[" * 200_000 + "]" * 200_000 + "}")
    found = refused(lookahead("render", SPEC, "--replay", path, "-o", tmp_path / "r.html"), "E912", 250)
    assert found.group(1).endswith("deep.json")


def test_a_trace_of_more_than_100000_steps_is_refused(tmp_path):
    step = {
        "state": [0, 0, 0],
        "robots": [1, 2, 3],
        "window_states": [],
        "supervisor_states": 1,
        "enabled": [],
        "fired": None,
    }
    trace = _trace()
    trace["steps"] = [step] * 100_001
    path = tmp_path / "long.json"
    path.write_text(json.dumps(trace), encoding="utf-8")
    refused(lookahead("render", SPEC, "--replay", path, "-o", tmp_path / "r.html"), "E913", 600)


def _events(tmp_path: Path) -> list[dict]:
    """The records of an event trace of the spec (lookahead run --events)."""
    path = tmp_path / "good.jsonl"
    assert lookahead("run", SPEC, "--no-timing", "--steps", "6", "--events", path).returncode == 0
    return [json.loads(line) for line in path.read_text().splitlines()]


def _write_events(path: Path, records: list[dict]) -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    return path


def test_strings_of_an_event_trace_reach_the_page_escaped(tmp_path):
    evil = "</script><script>alert(1)</script><img src=x onerror=alert(2)>\x1b[31m"
    records = _events(tmp_path)
    records[0]["settings"]["note"] = evil
    records[2]["note"] = evil
    records[-1].update(end="blocked", reason=evil, robots_involved=[1])
    _page_escapes(_write_events(tmp_path / "evil.jsonl", records), tmp_path / "r.html")


def test_an_event_trace_of_too_many_lines_is_refused(tmp_path):
    records = _events(tmp_path)
    path = tmp_path / "long.jsonl"
    path.write_text(json.dumps(records[0]) + "\n" + "{}\n" * 2_000_001, encoding="utf-8")
    found = refused(lookahead("render", SPEC, "--replay", path, "-o", tmp_path / "r.html"), "E913", 600)
    assert found.group(1).endswith("long.jsonl")


def test_an_event_trace_with_a_huge_snapshot_is_bounded(tmp_path):
    records = _events(tmp_path)
    records.insert(1, {"snapshot": 0, "robots": list(range(1, 1_000_001)), "cells": [0] * 1_000_000})
    path = _write_events(tmp_path / "huge.jsonl", records)
    refused(lookahead("render", SPEC, "--replay", path, "-o", tmp_path / "r.html"), "E914", 600)


# --- terminal, API, packaging ------------------------------------------------------------------


def test_terminal_escapes_in_an_include_path_are_escaped(tmp_path):
    spec_with(tmp_path, 'include "\x1b[2J\x1b]0;owned\x07.des"\n')
    child = lookahead("check", "attack.des", cwd=tmp_path)
    refused(child, "E102", 120)
    assert "\\x1b[2J" in child.stderr


def test_automaton_build_refuses_a_bad_initial_or_marked_state():
    from lookahead_dsl.automata import Automaton, Event

    for kwargs, what in (
        ({"initial": 5}, "initial state 5"),
        ({"marked": [0, 3]}, "marked state 3"),
        ({"initial": -1}, "initial state -1"),
    ):
        with pytest.raises(ValueError, match=f"{what}: state out of range"):
            Automaton.build("M", [Event(11, True)], 2, [(0, 11, 1)], **kwargs)


def test_a_missing_command_module_fails_loudly():
    code = (
        "import sys, importlib\n"
        "real = importlib.import_module\n"
        "def fake(name, *a):\n"
        "    if name == 'lookahead_dsl.cli.run':\n"
        "        raise ModuleNotFoundError(f'No module named {name!r}', name=name)\n"
        "    return real(name, *a)\n"
        "importlib.import_module = fake\n"
        "from lookahead_dsl.cli import main\n"
        "sys.exit(main(['check', sys.argv[1]]))\n"
    )
    child = python(code, SPEC)
    assert child.returncode == 1 and "Traceback" not in child.stderr
    assert "the `run` command is missing from this installation" in child.stderr


def test_connected_agrees_with_a_search():
    """Warehouse.connected (one pass of connected parts) answers as reachable."""
    import random

    from lookahead_dsl.semantics.model import Rack, Warehouse

    rnd = random.Random(7)
    pairs = 0
    for _ in range(150):
        rows, cols = rnd.randint(1, 8), rnd.randint(1, 8)
        cells = list(range(1, rows * cols + 1))
        racks = tuple(Rack(c) for c in rnd.sample(cells, rnd.randint(0, len(cells) // 2)))
        blocked = frozenset(rnd.sample(cells, min(3, len(cells)))) - {r.cell for r in racks}
        w = Warehouse(rows, cols, racks=racks, blocked=blocked)
        free = w.free_cells()
        for a in free:
            reach = w.reachable(a)
            for b in free:
                assert w.connected(a, b) == (b in reach)
                pairs += 1
    assert pairs > 10_000
