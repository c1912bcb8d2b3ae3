"""`lookahead serve` on an imported MovingAI crop with a simulated fleet over loopback
(tests/fleet_robots.py), checked from its log alone (tests/fleet_log_check.py);
and the log check itself catches a broken moves-in-flight rule."""

from __future__ import annotations

import asyncio
from pathlib import Path

from fleet_log_check import check_log
from fleet_robots import serve_fleet

from lookahead_dsl import api
from lookahead_dsl.host.journal import Journal, Record
from lookahead_dsl.importers import Crop

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "benchmarks" / "data"


def imported(tmp: Path, crop: Crop, robots: int | None = None):
    grid = api.read_movingai_map(str(DATA / "warehouse-10-20-10-2-1.map"))
    scen = str(DATA / "warehouse-10-20-10-2-1-random-1.scen")
    done = api.movingai_model(
        grid,
        api.read_movingai_scenario(scen, grid),
        robots=robots,
        crop=crop,
        scenario=scen,
        file=str(tmp / "crop.des"),
    )
    (tmp / "crop.des").write_text(api.movingai_spec(done), encoding="utf-8")
    return tmp / "crop.des", done.model


def test_serve_delivers_a_simulated_fleet_on_a_map_crop(tmp_path):
    spec, model = imported(tmp_path, Crop(0, 0, 30, 20))
    assert len(model.robots) == 7
    run = asyncio.run(serve_fleet(spec, model, tmp_path / "run.jsonl", move_s=0.01, heartbeat=1.0, timeout=300))
    assert run.summary.startswith("delivered:"), run.summary
    assert run.delivered == 7 and run.log.delivered == {r.id for r in model.robots}
    assert run.log.violations == []
    assert run.log.outcome == "delivered"
    assert run.log.events == int(run.summary.split()[1])  # the server's count of events fired
    assert run.log.most_moving >= 2  # robots did move at once
    assert (
        len(run.figures) == 9
        and run.figures[5] <= run.figures[6]
        and run.figures[7] <= run.figures[8]
        and run.figures[0] <= run.figures[1] <= run.figures[2]
    )
    assert run.peak_rss > 0


def _log(tmp: Path, records: list[Record]) -> Path:
    path = tmp / "hand.jsonl"
    j = Journal(path)
    j.append(Record.make("start", format=1, spec="x.des", spec_hash="0", robots=[1, 2], settings={}))
    for rec in records:
        j.append(rec)
    j.close()
    return path


def permit(robot, seq, src, dst):
    return Record.make("permit", robot=robot, seq=seq, event=1, dir="east", **{"from": src, "to": dst})


def done(robot, seq, cell, count):
    return Record.make("done", robot=robot, seq=seq, cell=cell, event=1, count=count)


def test_log_check_sees_two_robots_in_one_cell_and_a_moving_robots_two_cells(tmp_path):
    ok = [
        permit(1, 1, 0, 5),
        done(1, 1, 5, 1),
        permit(2, 1, 0, 4),
        done(2, 1, 4, 2),
        permit(1, 2, 5, 6),
        done(1, 2, 6, 3),
        permit(2, 2, 4, 5),
    ]
    assert check_log(_log(tmp_path, ok), cols=10, waiting=0, delivery=101).violations == []
    # robot 2 into 5 while robot 1 is still leaving it (5 -> 6); into 6 while robot 1 moves there
    leaving = ok[:5] + [permit(2, 2, 4, 5)]
    entering = [
        permit(1, 1, 0, 5),
        done(1, 1, 5, 1),
        permit(2, 1, 0, 7),
        done(2, 1, 7, 2),
        permit(1, 2, 5, 6),
        permit(2, 2, 7, 6),
    ]
    for bad, cell in ((leaving, 5), (entering, 6)):
        checked = check_log(_log(tmp_path, bad), cols=10, waiting=0, delivery=101)
        assert [v for v in checked.violations if f"into {cell}, held by robot 1" in v], checked.violations
    jump = check_log(
        _log(tmp_path, [permit(1, 1, 0, 5), done(1, 1, 5, 1), permit(1, 2, 5, 15 + 1)]),
        cols=10,
        waiting=0,
        delivery=101,
    )
    assert any("not a move to a neighbour" in v for v in jump.violations)
    wrong = check_log(_log(tmp_path, [permit(1, 1, 0, 5), done(1, 1, 4, 1)]), cols=10, waiting=0, delivery=101)
    assert any("not its move under way" in v for v in wrong.violations)


def test_an_interrupt_stops_the_run_with_its_figures_and_a_resumable_log(tmp_path):
    import signal
    import subprocess
    import sys

    spec, model = imported(tmp_path, Crop(0, 0, 30, 20))
    log = tmp_path / "run.jsonl"
    proc = subprocess.Popen(
        [sys.executable, "-m", "lookahead_dsl", "serve", str(spec), "--port", "0", "--log", str(log), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None and "listening on" in proc.stdout.readline()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert out.strip().splitlines()[-1].startswith("stopped: 0 events fired"), out
    assert f"--resume {log}" in err and "Traceback" not in err
    from lookahead_dsl.host.journal import read_journal

    assert [r.kind for r in read_journal(log)] == ["start"]  # no end: the run goes on when resumed


def test_serve_keeps_admission_and_lanes_on_a_map_crop(tmp_path):
    """The host with ``admit 3`` and ``--lanes``: from the log alone, at most
    three robots on the grid at any time (a permit in from the waiting area
    adds one, a ``done`` at the delivery takes one away) and every permitted
    move keeps to the lanes."""
    import json
    from dataclasses import replace

    from lookahead_dsl.importers import IMPORT_LOOKAHEAD

    grid = api.read_movingai_map(str(DATA / "warehouse-10-20-10-2-1.map"))
    scen = str(DATA / "warehouse-10-20-10-2-1-random-1.scen")
    spec = tmp_path / "lanes.des"
    done_ = api.movingai_model(
        grid,
        api.read_movingai_scenario(scen, grid),
        crop=Crop(0, 0, 30, 20),
        scenario=scen,
        file=str(spec),
        lookahead=replace(IMPORT_LOOKAHEAD, guard="rescue", admit=3),
        lanes=True,
    )
    spec.write_text(api.movingai_spec(done_), encoding="utf-8")
    model = api.load(str(spec))
    assert model.lookahead.admit == 3 and model.warehouse.lanes
    run = asyncio.run(serve_fleet(spec, model, tmp_path / "run.jsonl", move_s=0.01, heartbeat=1.0, timeout=300))
    assert run.summary.startswith("delivered:"), run.summary
    assert run.log.violations == [] and run.log.delivered == {r.id for r in model.robots}
    w = model.warehouse
    from test_lanes import STEP

    against = {c: tuple(-x for x in STEP[lane.direction]) for lane in w.lanes for c in lane.cells}
    on, most, moves = 0, 0, 0
    for line in (tmp_path / "run.jsonl").read_text(encoding="utf-8").splitlines():
        rec = json.loads(line)
        if rec["kind"] == "permit":
            a, b = rec["from"], rec["to"]
            if a == w.waiting:
                on += 1
            elif b != w.delivery_cell:
                (ra, ca), (rb, cb) = divmod(a - 1, w.cols), divmod(b - 1, w.cols)
                assert all(against.get(c) != (rb - ra, cb - ca) for c in (a, b)), rec
                moves += 1
        elif rec["kind"] == "done" and rec["cell"] == w.delivery_cell:
            on -= 1
        most = max(most, on)
    assert most == 3 and on == 0 and moves > 0
