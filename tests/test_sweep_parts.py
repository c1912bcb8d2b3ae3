"""The parts of a sweep without a cluster: makespan, the plan, the folder, the summary, the plots,
the instances, and the command line's refusals."""

from __future__ import annotations

import csv
import io
import sys
from dataclasses import replace
from pathlib import Path

import pytest
from conftest import ROOT

from lookahead_dsl import api, cli
from lookahead_dsl.online.metrics import makespan_lower_bound, moves, schedule
from lookahead_dsl.sweep import COLUMNS, KEY, SweepArgs, SweepRefused, load_sources
from lookahead_dsl.sweep.plan import differences, keep_robots, runs
from lookahead_dsl.sweep.plots import write_plots
from lookahead_dsl.sweep.store import ResultStore
from lookahead_dsl.sweep.summary import SUMMARY_COLUMNS, summary_text
from lookahead_dsl.sweep.task import execute
from lookahead_dsl.warehouse.instances import instance, some_model

SPEC = str(ROOT / "specs" / "paper_case_study.des")


# -- makespan ---------------------------------------------------------------------


def _occupancy(run, sched, outside):
    """(cell, robot, from, to) for every stay of a robot on a grid cell, its moves in and
    out included; 'to' is None while it is still there."""
    stays, where = [], {}
    for (
        (a, b, r),
        end,
    ) in zip(moves(run), sched.ends):
        grid = a not in outside and b not in outside
        begin = end - 1 if grid else end
        if r in where:
            cell, since = where.pop(r)
            stays.append((cell, r, since, end))
        if b not in outside:
            where[r] = (b, begin)
    stays += [(cell, r, since, None) for r, (cell, since) in where.items()]
    return stays


@pytest.mark.parametrize("choice,seed", [("smallest", 0), ("random", 3), ("progress", 0)])
def test_the_schedule_never_puts_two_robots_in_one_cell(choice, seed):
    model = api.load(SPEC)
    sup = api.OnlineSupervisor(model, choice=choice, seed=seed, guard="rescue")
    run = api.run_supervisor(sup)
    assert run.outcome == "delivered"
    out = sup.mutex.exempt
    sched = schedule(run, out)
    assert len(sched.ends) == run.events_fired
    stays = _occupancy(run, sched, out)
    for i, (c, r, a, b) in enumerate(stays):
        for c2, r2, a2, b2 in stays[i + 1 :]:
            if c == c2 and r != r2:
                assert b is not None and b2 is not None
                assert b <= a2 or b2 <= a, (c, r, a, b, r2, a2, b2)
    bound = makespan_lower_bound([sup.robot_model(r) for r in sup.robot_ids], out)
    assert bound == 19
    assert sched.makespan >= bound
    assert sched.sum_of_costs == sum(sched.finish.values()) >= sched.makespan
    grid_moves = sum(1 for a, b, _ in moves(run) if a not in out and b not in out)
    assert grid_moves == run.events_fired - 2 * 3  # every robot's move in and out are free
    for r in sup.robot_ids:  # a robot's grid moves take a tick each, one after another
        own = [end for (a, b, who), end in zip(moves(run), sched.ends) if who == r and a not in out and b not in out]
        assert own == sorted(own) and len(set(own)) == len(own) and sched.finish[r] == own[-1] >= len(own)


def test_one_robot_alone_takes_its_shortest_route():
    model = keep_robots(api.load(SPEC), 1)
    sup = api.OnlineSupervisor(model)
    run = api.run_supervisor(sup)
    sched = schedule(run, sup.mutex.exempt)
    bound = makespan_lower_bound([sup.robot_model(1)], sup.mutex.exempt)
    assert sched.makespan == sched.sum_of_costs == bound == run.events_fired - 2 == 19


# -- the plan ----------------------------------------------------------------------


def test_runs_are_every_combination_in_column_order():
    args = SweepArgs(specs=(SPEC,), lookahead=(2, 3), guard=("off", "rescue"), decompose=(True, False), seeds=2)
    sources = load_sources(args)
    jobs = list(runs(args, sources))
    assert len(jobs) == 2 * 2 * 2 * 2
    assert [j.index for j in jobs] == list(range(16))
    assert jobs[0].key == (SPEC, "3", "2", "optimistic", "window", "smallest", "off", "0", "on", "0")
    assert jobs[1].key[-1] == "1" and jobs[2].key[-2] == "off" and jobs[4].key[6] == "rescue"
    assert jobs[8].key[2] == "3"
    assert dict(jobs[3].settings) == {
        "n": 2,
        "attitude": "optimistic",
        "reading": "window",
        "choice": "smallest",
        "guard": "off",
        "grow": 0,
        "decompose": False,
        "seed": 1,
    }
    assert len({j.key for j in jobs}) == len({j.name for j in jobs}) == 16


def test_robots_keeps_the_first_robots_and_slack_makes_variants():
    args = SweepArgs(specs=(str(ROOT / "specs" / "paper_remark2.des"),), robots=(2, 4), slack=(0, 2))
    sources = load_sources(args)
    assert [(s.spec.rsplit("/", 1)[1], s.robots) for s in sources] == [
        ("paper_remark2.des shortest", 2),
        ("paper_remark2.des shortest", 4),
        ("paper_remark2.des slack 2", 2),
        ("paper_remark2.des slack 2", 4),
    ]
    assert [r.id for r in sources[0].model.robots] == [1, 2]
    assert sources[2].model.lookahead.path == "slack" and sources[2].model.lookahead.slack == 2
    assert sources[0].digest != sources[2].digest
    with pytest.raises(ValueError, match="has 4 robots, fewer than --robots 5"):
        load_sources(replace(args, robots=(5,)))


MAP = ROOT / "benchmarks" / "data" / "warehouse-10-20-10-2-1.map"
SCEN = ROOT / "benchmarks" / "data" / "warehouse-10-20-10-2-1-random-1.scen"


def _optimal_inside(x0, y0, x1, y1):
    """The scenario's optimal lengths (its last column) of the agents whose start and goal
    lie in the rectangle, in file order."""
    out = []
    for line in SCEN.read_text().splitlines()[1:]:
        f = line.split("\t")
        sx, sy, gx, gy = map(int, f[4:8])
        if all(x0 <= x <= x1 for x in (sx, gx)) and all(y0 <= y <= y1 for y in (sy, gy)):
            out.append(int(float(f[8])))
    return out


def test_robots_keeps_the_first_agents_of_an_imported_map(tmp_path):
    """``--robots 2,3`` on a spec from ``lookahead import movingai``: robots 1..n with their
    tasks; alone on their routes here, each takes its scenario's optimal length (4-connected
    shortest path), so the lower bound is the longest and the sum of costs adds them."""
    spec = tmp_path / "crop.des"
    assert (
        cli.main(["import", "movingai", str(MAP), str(SCEN), "--robots", "4", "--crop", "20,10,70,30", "-o", str(spec)])
        == 0
    )
    full = api.load(str(spec))
    optimal = _optimal_inside(20, 10, 70, 30)[:4]
    assert optimal == [10, 54, 31, 14]
    args = SweepArgs(specs=(str(spec),), robots=(2, 3))
    sources = load_sources(args)
    assert [s.robots for s in sources] == [2, 3]
    for s in sources:
        assert s.model.robots == full.robots[: s.robots]
    rows = [execute(sources[j.source].model, sources[j.source].digest, j) for j in runs(args, sources)]
    for row, n in zip(rows, (2, 3)):
        assert (row["robots"], row["outcome"]) == (str(n), "delivered")
        assert int(row["makespan_lower_bound"]) == max(optimal[:n]) == int(row["makespan"])
        assert int(row["sum_of_costs"]) == sum(optimal[:n])
        assert int(row["events"]) == sum(optimal[:n]) + 2 * n  # each robot's move in and out


def test_instances_are_the_seeded_generator_s():
    args = SweepArgs(instances=3, robots=(3, 4))
    sources = load_sources(args)
    assert [s.spec for s in sources] == [f"random 6x8 #{i}" for i in range(3)] * 2
    assert {s.family for s in sources} == {"random 6x8"}
    for s in sources:
        i = int(s.spec.split("#")[1])
        old, _ = some_model(10_000 * s.robots + i, s.robots, 6, 8)  # the benchmarks' instances
        assert replace(s.model, file="") == replace(old, file="")
    assert instance(2, 4) == sources[5].model
    with pytest.raises(ValueError, match="--instances needs --robots"):
        load_sources(SweepArgs(instances=2))


def test_differences_name_each_argument():
    a = SweepArgs(specs=("a.des",), lookahead=(2, 3), decompose=(True,), seeds=10, models=("x",))
    b = replace(a, lookahead=None, decompose=(True, False), seeds=20, models=("y",))
    assert differences(a, b) == [
        "--lookahead: 2,3 before, (not given) now",
        "--decompose: on before, on,off now",
        "--seeds: 10 before, 20 now",
        "the specs' contents (a spec or an include changed)",
    ]
    assert differences(a, a) == []
    assert SweepArgs.from_json(a.to_json()) == a


# -- the folder --------------------------------------------------------------------


def _row(seed: int, outcome: str = "delivered") -> dict[str, str]:
    row = dict.fromkeys(COLUMNS, "1")
    row.update(spec="s.des", seed=str(seed), outcome=outcome)
    return row


def test_the_folder_keeps_whole_rows_and_rewrites_them_in_plan_order(tmp_path):
    args = SweepArgs(specs=("s.des",), seeds=3)
    with ResultStore(tmp_path, args) as store:
        store.append(_row(2))
        store.append(_row(0))
    with open(tmp_path / "results.csv", "a", encoding="utf-8") as f:
        f.write("s.des,1,1,1,1,1,1,1,1,1,deliv")  # torn by a kill
    with ResultStore(tmp_path, args) as store:
        assert sorted(k[-1] for k in store.done) == ["0", "2"]
        store.append(_row(1, "blocked"))
        order = [tuple(_row(s)[k] for k in KEY) for s in range(3)]
        rows = store.finish(order)
    assert [r["seed"] for r in rows] == ["0", "1", "2"]
    text = (tmp_path / "results.csv").read_text()
    assert text.splitlines()[0] == ",".join(COLUMNS) and len(text.splitlines()) == 4
    assert "deliv\n" not in text and "deliv," not in text.replace("delivered,", "")
    with pytest.raises(SweepRefused, match="--seeds: 3 before, 4 now"), ResultStore(tmp_path, replace(args, seeds=4)):
        pass


def test_a_folder_with_results_of_no_sweep_is_refused(tmp_path):
    (tmp_path / "results.csv").write_text("a,b\n")
    with pytest.raises(SweepRefused, match="not a sweep's folder"), ResultStore(tmp_path, SweepArgs()):
        pass


# -- one run, the summary and the plots -------------------------------------------


@pytest.fixture(scope="module")
def rows():
    """Rows of a small sweep done in this process (the worker's function, no cluster)."""
    args = SweepArgs(specs=(SPEC,), choice=("random",), guard=("off", "rescue"), seeds=6)
    sources = load_sources(args)
    return [execute(sources[j.source].model, sources[j.source].digest, j) for j in runs(args, sources)]


def test_the_summary_counts_each_combination(rows):
    text = summary_text(rows, {SPEC: "case"})
    table = list(csv.DictReader(io.StringIO(text)))
    assert tuple(table[0]) == SUMMARY_COLUMNS
    assert [(t["spec"], t["guard"], t["runs"]) for t in table] == [("case", "off", "6"), ("case", "rescue", "6")]
    for t in table:
        mine = [r for r in rows if r["guard"] == t["guard"]]
        delivered = sum(r["outcome"] == "delivered" for r in mine)
        assert int(t["delivered"]) == delivered and float(t["delivered_rate"]) == round(delivered / 6, 4)
        assert int(t["delivered"]) + int(t["blocked"]) == 6
    assert table[1]["delivered"] == "6"  # the rescue guard delivers every run
    spans = sorted(int(r["makespan"]) for r in rows if r["guard"] == "rescue")
    assert float(table[1]["makespan_median"]) == (spans[2] + spans[3]) / 2


def test_plots_are_the_same_bytes_for_the_same_rows(rows, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    first = write_plots(rows, {}, a)
    second = write_plots(list(rows), {}, b)
    assert (
        [p.name for p in first]
        == [p.name for p in second]
        == [f"{n}.{f}" for n in ("delivered_rate", "decision_time", "makespan") for f in ("png", "svg")]
    )
    for p, q in zip(first, second):
        assert p.read_bytes() == q.read_bytes(), p.name
    svg = (a / "makespan.svg").read_text()
    assert "<dc:date>" not in svg and "Matplotlib v" not in svg
    assert b"Software" not in (a / "makespan.png").read_bytes()[:200]
    assert {r["outcome"] for r in rows} == {"delivered", "blocked"}
    write_plots([dict(r, outcome="delivered") for r in rows], {}, b)
    assert (a / "delivered_rate.svg").read_bytes() != (b / "delivered_rate.svg").read_bytes()


# -- the command line ----------------------------------------------------------------


@pytest.mark.parametrize(
    "argv,message",
    [
        ([SPEC, "--reading", "window,sideways"], "invalid choice: 'sideways' (choose from window, horizon, local)"),
        ([SPEC, "--decompose", "yes"], "invalid choice: 'yes' (choose from on, off)"),
        ([SPEC, "--lookahead", "0"], "the lookahead must be at least 1"),
        ([SPEC, "--lookahead", "2,,3"], "an empty entry"),
        ([], "give a SPEC or --instances K"),
        ([SPEC, "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers is for the local cluster"),
        ([SPEC, "--robots", "4"], "fewer than --robots 4"),
        ([str(ROOT / "specs" / "small_factory.des")], "has no warehouse with robots"),
        (["--instances", "3", "--grid", "2x9", "--robots", "3"], "not ROWSxCOLS"),
        ([SPEC, "--scheduler", "127.0.0.1"], "not tcp://HOST:PORT: '127.0.0.1'"),
        ([SPEC, "--scheduler", "tcp://127.0.0.1:99999"], "not tcp://HOST:PORT"),
    ],
)
def test_bad_usage_says_why(argv, message, tmp_path, capsys):
    assert _status(["sweep", *argv, "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def _status(argv: list[str]) -> int:
    """The exit code, from argparse's exit or the command's return."""
    try:
        return cli.main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def test_without_the_extra_the_command_says_what_to_install(monkeypatch, tmp_path, capsys):
    for name in [m for m in sys.modules if m.startswith("lookahead_dsl.sweep")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert cli.main(["sweep", SPEC, "-o", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "distributed is not installed" in err and "pip install 'lookahead-dsl[sweep]'" in err


def test_a_spec_with_errors_gets_its_diagnostics(tmp_path, capsys):
    bad = tmp_path / "bad.des"
    bad.write_text(Path(SPEC).read_text().replace("lookahead 3", "lookahead three"))
    assert cli.main(["sweep", str(bad), "-o", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "bad.des:" in err and "error[" in err and "Traceback" not in err


def test_a_varied_setting_gets_lines_of_its_own(tmp_path):
    """Rows of a --grow 0,6 sweep: one line per grow value (not pooled), at the rates of its rows."""
    rows = []
    for grow, delivered in (("0", 1), ("6", 3)):
        for seed in range(4):
            row = dict.fromkeys(COLUMNS, "")
            row.update(
                spec="s.des",
                robots="3",
                lookahead="3",
                attitude="optimistic",
                reading="window",
                choice="random",
                guard="off",
                grow=grow,
                decompose="off",
                seed=str(seed),
                outcome="delivered" if seed < delivered else "blocked",
                makespan_lower_bound="19",
            )
            rows.append(row)
    write_plots(rows, {}, tmp_path)
    svg = (tmp_path / "delivered_rate.svg").read_text()
    assert "<!-- window, guard off, grow 0 -->" in svg and "<!-- window, guard off, grow 6 -->" in svg
    write_plots([dict(r, grow="0") for r in rows], {}, tmp_path)
    assert "grow" not in (tmp_path / "delivered_rate.svg").read_text()
