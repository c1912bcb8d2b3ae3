"""The MovingAI reader and the model and spec made from it: checked against an
independent parse of the files in this test, networkx distances and the
scenario's own optimal lengths; bad files give positioned diagnostics."""

from __future__ import annotations

import os
import random
import re
from pathlib import Path

import networkx as nx
import pytest
from conftest import ROOT

from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.importers import (
    MAX_BYTES,
    Crop,
    ImportOptionError,
    lookahead_line,
    movingai_model,
    movingai_spec,
    movingai_warehouse,
    parse_map,
    parse_scenario,
    read_map,
    read_scenario,
)
from lookahead_dsl.semantics.model import Lookahead
from lookahead_dsl.warehouse import robot_models
from lookahead_dsl.warehouse.free_grid import FreeGrid

DATA = ROOT / "benchmarks" / "data"
MAP = DATA / "warehouse-10-20-10-2-1.map"
SCEN = DATA / "warehouse-10-20-10-2-1-random-1.scen"


def independent_map(path: Path) -> tuple[int, int, list[str]]:
    """(width, height, rows), read without the package."""
    lines = path.read_text().splitlines()
    height, width = int(lines[1].split()[1]), int(lines[2].split()[1])
    return width, height, lines[4 : 4 + height]


def independent_agents(path: Path) -> list[tuple[int, int, int, int, int]]:
    """(start x, start y, goal x, goal y, optimal length) per scenario line."""
    out = []
    for line in path.read_text().splitlines()[1:]:
        f = line.split("\t")
        out.append((int(f[4]), int(f[5]), int(f[6]), int(f[7]), int(float(f[8]))))
    return out


def grid_graph_of(rows: list[str], x0: int = 0, y0: int = 0) -> nx.Graph:
    """The 4-connected graph of the free cells, nodes (x, y) in map coordinates."""
    g = nx.Graph()
    for y, row in enumerate(rows, start=y0):
        for x, char in enumerate(row, start=x0):
            if char == ".":
                g.add_node((x, y))
                for other in ((x - 1, y), (x, y - 1)):
                    if other in g:
                        g.add_edge((x, y), other)
    return g


@pytest.fixture(scope="module")
def full():
    grid = read_map(str(MAP))
    return movingai_model(grid, read_scenario(str(SCEN), grid), scenario=str(SCEN))


def test_the_map_and_scenario_read_as_the_independent_parse(full):
    width, height, rows = independent_map(MAP)
    model = full.model
    w = model.warehouse
    assert (w.rows, w.cols) == (height, width) == (63, 161)
    free = {y * width + x + 1 for y, row in enumerate(rows) for x, c in enumerate(row) if c == "."}
    assert len(free) == 5699 and set(w.free_cells()) == free
    assert w.blocked == frozenset(range(1, width * height + 1)) - free
    agents = independent_agents(SCEN)
    assert len(agents) == len(model.robots) == 1000
    assert [(r.id, r.tasks[0].start, r.tasks[0].item, r.tasks[0].goal) for r in model.robots] == [
        (k, sy * width + sx + 1, None, gy * width + gx + 1) for k, (sx, sy, gx, gy, _) in enumerate(agents, 1)
    ]
    assert len({r.tasks[0].start for r in model.robots}) == len({r.tasks[0].goal for r in model.robots}) == 1000


def test_shortest_paths_agree_with_the_scenario_lengths(full):
    """The last column of this file is the 4-connected optimal length: every
    agent's shortest path has it, in the flat grid and in the robot models."""
    agents = independent_agents(SCEN)
    grid = FreeGrid(full.model.warehouse)
    for robot, (*_, optimal) in zip(full.model.robots, agents):
        levels, _ = grid.shortest_paths(robot.tasks[0].start, robot.tasks[0].goal)
        assert len(levels) - 1 == optimal, robot.id
    sub = movingai_model(full.grid, list(full.agents), robots=150)
    for rm, (*_, optimal) in zip(robot_models(sub.model), agents):
        depth = nx.single_source_shortest_path_length(nx.DiGraph([(s, t) for s, _, t in rm.automaton.transitions()]), 0)
        assert depth[rm.delivery] == optimal + 2  # in from the waiting area, out to the delivery


def test_robot_models_on_the_map_agree_with_networkx():
    """Cells of every shortest path, for a sample of agents, from networkx
    distances on the independently parsed map."""
    width, _, rows = independent_map(MAP)
    g = grid_graph_of(rows)
    grid = read_map(str(MAP))
    done = movingai_model(grid, read_scenario(str(SCEN), grid), robots=12)
    for rm, agent in zip(robot_models(done.model), done.agents):
        a, b = agent.start, agent.goal
        da, db = nx.single_source_shortest_path_length(g, a), nx.single_source_shortest_path_length(g, b)
        on = {y * width + x + 1 for (x, y) in da if (x, y) in db and da[(x, y)] + db[(x, y)] == da[b]}
        assert set(rm.cells) - {0, done.model.warehouse.delivery_cell} == on


CROP = Crop(20, 10, 70, 30)


def independent_crop(crop: Crop):
    """(width, free cells, agents kept as (sx, sy, gx, gy), agents inside) of
    the crop, from the independent parse and networkx connectivity."""
    _, _, rows = independent_map(MAP)
    inner = [row[crop.x0 : crop.x1 + 1] for row in rows[crop.y0 : crop.y1 + 1]]
    width = crop.x1 - crop.x0 + 1
    free = {y * width + x + 1 for y, row in enumerate(inner) for x, c in enumerate(row) if c == "."}
    g = grid_graph_of(inner, crop.x0, crop.y0)
    inside = [(sx, sy, gx, gy) for sx, sy, gx, gy, _ in independent_agents(SCEN) if (sx, sy) in g and (gx, gy) in g]
    kept = [(sx, sy, gx, gy) for sx, sy, gx, gy in inside if nx.has_path(g, (sx, sy), (gx, gy))]
    return width, free, kept, len(inside), g


def test_a_crop_keeps_its_cells_and_the_agents_connected_inside_it(full):
    width, free, want, inside, g = independent_crop(CROP)
    done = movingai_model(full.grid, list(full.agents), crop=CROP)
    w = done.model.warehouse
    assert (w.rows, w.cols) == (21, 51) == (CROP.height, width)
    assert set(w.free_cells()) == free
    assert [(*a.start, *a.goal) for a in done.agents] == want and len(want) >= 8
    assert done.cut_off == inside - len(want) and done.outside == 1000 - inside
    for robot, (sx, sy, gx, gy) in zip(done.model.robots, want):
        assert robot.tasks[0].stops == (
            ("start", (sy - CROP.y0) * width + sx - CROP.x0 + 1),
            ("goal", (gy - CROP.y0) * width + gx - CROP.x0 + 1),
        )
    for rm, (sx, sy, gx, gy) in zip(robot_models(done.model), want):
        # every state of one shortest path at least: the path's cells and 0, the delivery
        assert len(set(rm.cells)) >= nx.shortest_path_length(g, (sx, sy), (gx, gy)) + 3


def test_agents_cut_off_by_a_crop_are_left_out():
    """A wall splits the crop: the agent across it is left out, the others kept."""
    grid = parse_map("type octile\nheight 3\nwidth 5\nmap\n..@..\n..@..\n.....\n", "w.map")
    lines = [
        "version 1",
        "0\tw.map\t5\t3\t0\t0\t4\t0\t6",
        "0\tw.map\t5\t3\t0\t1\t1\t0\t2",
        "0\tw.map\t5\t3\t3\t0\t4\t2\t3",
        "0\tw.map\t5\t3\t1\t2\t4\t2\t3",
    ]
    agents = parse_scenario("\n".join(lines), "w.scen", grid)
    whole = movingai_model(grid, agents)
    assert len(whole.agents) == 4 and whole.cut_off == whole.outside == 0
    top = movingai_model(grid, agents, crop=Crop(0, 0, 4, 1))
    assert [a.line for a in top.agents] == [3] and top.cut_off == 1 and top.outside == 2
    assert top.model.warehouse.blocked == frozenset({3, 8})


def _spec_facts(text: str) -> tuple[tuple[int, int], set[int], list[tuple[int, int, int]], str]:
    """(grid, blocked cells, robots, lookahead line) read from the spec text
    with regular expressions: an independent reading of what it says."""
    body = re.sub(r"#[^\n]*", "", text)
    rows, cols = map(int, re.search(r"grid (\d+) x (\d+)", body).groups())
    blocked: set[int] = set()
    for chunk in re.findall(r"blocked([\d.\s]+)", body):
        for item in chunk.split():
            a, _, b = item.partition("..")
            blocked.update(range(int(a), int(b or a) + 1))
    robots = [tuple(map(int, m)) for m in re.findall(r"robot (\d+) \{ start (\d+)  goal (\d+) \}", body)]
    return (rows, cols), blocked, robots, body.strip().splitlines()[-1]


GOLDEN = ROOT / "tests" / "cases" / "import" / "warehouse_crop.des"


def test_the_golden_crop_spec_says_what_the_map_says(full, update_golden):
    from conftest import check_golden

    done = movingai_model(full.grid, list(full.agents), robots=8, crop=CROP, scenario=str(SCEN))
    check_golden(GOLDEN, movingai_spec(done), update_golden)
    text = GOLDEN.read_text(encoding="utf-8")
    size, blocked, robots, last = _spec_facts(text)
    width, free, kept, _, _ = independent_crop(CROP)
    assert size == (CROP.height, width)
    assert blocked == set(range(1, CROP.height * width + 1)) - free
    assert robots == [
        (k, (sy - CROP.y0) * width + sx - CROP.x0 + 1, (gy - CROP.y0) * width + gx - CROP.x0 + 1)
        for k, (sx, sy, gx, gy) in enumerate(kept[:8], 1)
    ]
    assert last == "lookahead 3 optimistic local choice progress guard plan"
    assert "--robots 8 --crop 20,10,70,30" in text and str(ROOT) not in text


def test_the_spec_of_the_whole_map_is_short_and_the_same_every_time(full):
    text = movingai_spec(full)
    assert text == movingai_spec(movingai_model(full.grid, list(full.agents), scenario=str(SCEN)))
    size, blocked, robots, _ = _spec_facts(text)
    assert size == (63, 161) and blocked == set(full.model.warehouse.blocked) and len(robots) == 1000
    assert len(text.splitlines()) < 1200 and max(map(len, text.splitlines())) < 120


@pytest.mark.parametrize(
    "lookahead",
    [
        Lookahead(),
        Lookahead(2, "conservative", "window", choice="random", seed=4, grow=5),
        Lookahead(4, path="slack", slack=2, choice="progress", guard="filter"),
    ],
)
def test_the_lookahead_line_names_the_settings(lookahead):
    line = lookahead_line(lookahead)
    assert line.startswith(f"lookahead {lookahead.n} {lookahead.attitude} {lookahead.reading}")
    for word, wanted in (
        ("decompose", lookahead.decompose),
        ("seed", lookahead.choice == "random"),
        ("slack", lookahead.path == "slack"),
        ("grow", bool(lookahead.grow)),
        ("guard", lookahead.guard != "off"),
        ("choice", lookahead.choice != "smallest"),
    ):
        assert (word in line.split()) == wanted, (word, line)


def test_random_scenarios_of_our_own_read_back(full, tmp_path):
    """Other scenarios: random distinct starts and goals on free cells."""
    rng = random.Random(7)
    width, height, rows = independent_map(MAP)
    free = [(x, y) for y, row in enumerate(rows) for x, c in enumerate(row) if c == "."]
    starts, goals = rng.sample(free, 40), rng.sample(free, 40)
    lines = ["version 1"] + [
        f"{k % 10}\tmap.map\t{width}\t{height}\t{s[0]}\t{s[1]}\t{g[0]}\t{g[1]}\t0"
        for k, (s, g) in enumerate(zip(starts, goals))
    ]
    path = tmp_path / "mine.scen"
    path.write_text("\n".join(lines) + "\n")
    agents = read_scenario(str(path), full.grid)
    assert [(a.start, a.goal, a.line) for a in agents] == [(s, g, k + 2) for k, (s, g) in enumerate(zip(starts, goals))]
    done = movingai_model(full.grid, agents, robots=40)
    g = grid_graph_of(rows)
    grid = FreeGrid(done.model.warehouse)
    for robot, s, t in zip(done.model.robots, starts, goals):
        levels, _ = grid.shortest_paths(robot.tasks[0].start, robot.tasks[0].goal)
        assert len(levels) - 1 == nx.shortest_path_length(g, s, t)


def test_options_that_do_not_fit_are_refused(full):
    with pytest.raises(ImportOptionError, match="has 1000 agents"):
        movingai_model(full.grid, list(full.agents), robots=1001)
    with pytest.raises(ImportOptionError, match="inside the crop"):
        movingai_model(full.grid, list(full.agents), robots=500, crop=CROP)
    for crop in (Crop(0, 0, 161, 10), Crop(5, 5, 4, 9), Crop(-1, 0, 3, 3)):
        with pytest.raises(ImportOptionError, match="not a rectangle of the map"):
            movingai_model(full.grid, list(full.agents), crop=crop)


HEADER = "type octile\nheight 2\nwidth 3\nmap\n"


@pytest.mark.parametrize(
    "text, code, line, col, words",
    [
        ("type hex\nheight 2\nwidth 3\nmap\n...\n...\n", "E941", 1, 1, "expected `type octile`"),
        ("type octile\nheight two\nwidth 3\nmap\n...\n...\n", "E941", 2, 8, "not a whole number"),
        ("type octile\nwidth 3\nwidth 3\nmap\n...\n...\n", "E941", 3, 1, "expected `height N`"),
        ("type octile\nheight 2\nwidth 3\nmaps\n...\n...\n", "E941", 4, 1, "expected `map`"),
        ("type octile\nheight 5000\nwidth 5000\nmap\n", "E941", 2, 1, "larger than"),
        (HEADER + "...\n.x.\n", "E942", 6, 2, "unknown map character `x`"),
        (HEADER + "...\n....\n", "E942", 6, 4, "has 4 characters"),
        (HEADER + "...\n", "E942", 5, 1, "has 1 rows"),
        (HEADER + "...\n...\nmore\n", "E942", 7, 1, "text after the last row"),
    ],
)
def test_bad_maps_are_positioned_diagnostics(text, code, line, col, words):
    with pytest.raises(DiagnosticError) as err:
        parse_map(text, "bad.map")
    first = err.value.diagnostics[0]
    assert (first.code, first.span.file, first.span.line, first.span.col) == (code, "bad.map", line, col)
    assert words in first.message and first.hint


GRID = parse_map(HEADER + "..@\n...\n", "tiny.map")


@pytest.mark.parametrize(
    "text, code, line, col, words",
    [
        ("version one\n", "E943", 1, 1, "expected `version 1`"),
        ("version 1\n0\ttiny.map\t3\t2\t0\t0\t2\n", "E944", 2, 1, "9 tab-separated fields, this one 7"),
        ("version 1\n0\ttiny.map\t3\t2\t0\tz\t2\t1\t3\n", "E944", 2, 18, "start y `z`"),
        ("version 1\n0\ttiny.map\t3\t2\t0\t0\t2\t1\tlong\n", "E944", 2, 24, "optimal length `long`"),
        ("version 1\n0\ttiny.map\t4\t2\t0\t0\t2\t1\t3\n", "E945", 2, 12, "map width 4"),
        ("version 1\n0\ttiny.map\t3\t2\t2\t0\t0\t1\t3\n", "E945", 2, 16, "the start (2, 0) is an obstacle"),
        ("version 1\n0\ttiny.map\t3\t2\t0\t0\t3\t1\t3\n", "E945", 2, 20, "the goal (3, 1) is outside the map"),
    ],
)
def test_bad_scenarios_are_positioned_diagnostics(text, code, line, col, words):
    with pytest.raises(DiagnosticError) as err:
        parse_scenario(text, "bad.scen", GRID)
    first = err.value.diagnostics[0]
    assert (first.code, first.span.line, first.span.col) == (code, line, col), first
    assert words in first.message


def test_every_bad_line_is_reported_up_to_a_bound():
    text = "version 1\n" + "0\ttiny.map\t3\t2\t2\t0\t0\t1\t3\n" * 500
    with pytest.raises(DiagnosticError) as err:
        parse_scenario(text, "bad.scen", GRID)
    assert [d.span.line for d in err.value.diagnostics] == list(range(2, 22))


def test_files_are_read_bounded(tmp_path):
    with pytest.raises(DiagnosticError, match="not a regular file"):
        read_map(str(tmp_path))
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(DiagnosticError, match="not a regular file"):
        read_map(str(fifo))  # never waits for a writer
    big = tmp_path / "big.map"
    with open(big, "wb") as f:
        f.truncate(MAX_BYTES + 1)
    with pytest.raises(DiagnosticError, match="larger than"):
        read_map(str(big))
    with pytest.raises(DiagnosticError, match="cannot read the scen file"):
        read_scenario(str(tmp_path / "missing.scen"))
    binary = tmp_path / "bin.map"
    binary.write_bytes(b"type octile\nheight 1\n\xff\xfe")
    with pytest.raises(DiagnosticError) as err:
        read_map(str(binary))
    d = err.value.diagnostics[0]
    assert (d.code, d.span.line, d.span.col) == ("E940", 3, 1) and "not text" in d.message


def test_crlf_and_free_letters_are_read():
    grid = parse_map(HEADER.replace("\n", "\r\n") + "G.S\r\n@OT\r\n", "dos.map")
    assert grid.free_count == 3 and grid.rows == ("G.S", "@OT")
    agents = parse_scenario("version 1.0\r\n3 tiny.map 3 2 0 0 2 0 2.5\r\n", "spaces.scen", grid)
    assert agents[0].bucket == 3 and agents[0].goal == (2, 0) and agents[0].optimal == 2.5


def test_the_doctests():
    import doctest

    from lookahead_dsl.importers import movingai
    from lookahead_dsl.warehouse import free_grid

    for module in (movingai, movingai_warehouse, free_grid):
        result = doctest.testmod(module)
        assert result.attempted and not result.failed, module.__name__


# --- the command line ---------------------------------------------------------


def _import(*args, cwd=ROOT):
    from conftest import run_cli

    return run_cli("import", "movingai", *args, cwd=cwd, timeout=120)


def test_the_command_writes_the_golden_crop(tmp_path):
    out = tmp_path / "crop.des"
    done = _import(
        "benchmarks/data/warehouse-10-20-10-2-1.map",
        "benchmarks/data/warehouse-10-20-10-2-1-random-1.scen",
        "--robots",
        "8",
        "--crop",
        "20,10,70,30",
        "-o",
        str(out),
    )
    assert done.returncode == 0, done.stderr
    assert out.read_bytes() == GOLDEN.read_bytes()
    free = independent_crop(CROP)[1]
    assert f"8 robots on a 21 x 51 grid ({len(free)} free cells)" in done.stderr
    again = _import(str(MAP), str(SCEN), "--robots", "8", "--crop", "20,10,70,30", cwd=tmp_path)
    assert again.returncode == 0 and again.stdout.encode() == GOLDEN.read_bytes()  # any folder, any path


@pytest.mark.parametrize(
    "args, words",
    [
        (["--robots", "1001"], "--robots 1001: the scenario has 1000 agents"),
        (["--robots", "0"], "--robots must be at least 1"),
        (["--robots", "11", "--crop", "20,10,70,30"], "has 10 agents inside the crop"),
        (["--crop", "1,2,3"], "a crop is X0,Y0,X1,Y1"),
        (["--crop", "1,2,3,-4"], "a crop is X0,Y0,X1,Y1"),
        (["--crop", "0,0,161,62"], "is not a rectangle of the map"),
    ],
)
def test_options_that_do_not_fit_are_usage_errors(args, words):
    done = _import(str(MAP), str(SCEN), *args)
    assert done.returncode == 2 and words in done.stderr and "Traceback" not in done.stderr, done.stderr
    assert done.stdout == ""


def test_swapped_and_bad_files_are_diagnostics(tmp_path):
    done = _import(str(SCEN), str(MAP))
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert f"{SCEN}:1:1: error[E941]" in done.stderr and "give the .map file first" in done.stderr
    bad = tmp_path / "bad.scen"
    bad.write_text("version 1\n0\tw.map\t161\t63\t0\t0\t5\t5\t3\n")
    done = _import(str(MAP), str(bad))
    assert done.returncode == 1 and f"{bad}:2:16: error[E945]: the start (0, 0) is an obstacle" in done.stderr
    assert "   2 | 0\tw.map" not in done.stderr and "^~~" in done.stderr
    binary = tmp_path / "bin.map"
    binary.write_bytes(bytes(range(256)) * 4)
    done = _import(str(binary), str(SCEN))
    assert done.returncode == 1 and "error[E94" in done.stderr and "Traceback" not in done.stderr
    assert not re.search(r"[\x00-\x08\x0b-\x1f\x7f]", done.stderr)
    done = _import(str(tmp_path), str(SCEN))
    assert done.returncode == 1 and "error[E940]" in done.stderr and "not a regular file" in done.stderr


# --- the spec text read back by the language ----------------------------------


def _same_model(loaded, built) -> None:
    assert loaded.warehouse == built.warehouse and loaded.robots == built.robots
    assert loaded.mutex == built.mutex and loaded.lookahead == built.lookahead
    assert loaded.lookahead.written == built.lookahead.written  # the host's guard reads it


def test_the_golden_crop_loads_back_as_the_model(full):
    from lookahead_dsl import api

    done = movingai_model(full.grid, list(full.agents), robots=8, crop=CROP, scenario=str(SCEN))
    _same_model(api.load(str(GOLDEN)), done.model)
    from conftest import run_cli

    checked = run_cli("check", GOLDEN)
    assert checked.returncode == 0 and "ok (8 robots, 21x51 grid)" in checked.stdout, checked.stderr
    assert run_cli("fmt", "--check", GOLDEN).returncode == 0  # already in the canonical layout


def test_the_golden_crop_runs_safely_along_shortest_paths():
    """Delivered, never two robots in one cell, and each robot moves exactly
    its shortest path (networkx on the independent parse) plus in and out."""
    import json

    from conftest import run_cli

    done = run_cli("run", GOLDEN, "--json", "--no-timing")
    assert done.returncode == 0, done.stderr
    run = json.loads(done.stdout)
    assert run["outcome"] == "delivered"
    for step in run["steps"]:
        cells = [c for c in step["state"] if 1 <= c <= CROP.width * CROP.height]
        assert len(cells) == len(set(cells)), step["state"]
    _, _, kept, _, g = independent_crop(CROP)
    moves = sum(nx.shortest_path_length(g, (sx, sy), (gx, gy)) + 2 for sx, sy, gx, gy in kept[:8])
    assert run["events_fired"] == moves


def test_the_import_of_the_whole_map_loads_back(tmp_path, full):
    from lookahead_dsl import api

    out = tmp_path / "w.des"
    done = _import(str(MAP), str(SCEN), "-o", str(out))
    assert done.returncode == 0, done.stderr
    _same_model(api.load(str(out)), full.model)


def test_a_map_larger_than_a_warehouse_must_be_cropped():
    from lookahead_dsl.semantics.grid import MAX_CELLS as LIMIT

    rows = ["." * 300] * 300
    grid = parse_map("type octile\nheight 300\nwidth 300\nmap\n" + "\n".join(rows) + "\n", "big.map")
    agents = parse_scenario("version 1\n0\tbig.map\t300\t300\t0\t0\t9\t9\t18\n", "big.scen", grid)
    with pytest.raises(ImportOptionError, match=f"more than the {LIMIT:,} a warehouse may have"):
        movingai_model(grid, agents)
    done = movingai_model(grid, agents, crop=Crop(0, 0, 99, 99))
    assert done.model.warehouse.rows * done.model.warehouse.cols == 10_000 <= LIMIT
