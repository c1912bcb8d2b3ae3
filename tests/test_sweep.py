"""`lookahead sweep`: the issue's sweep on a local cluster, on a `dask scheduler` with two
`dask worker`s on loopback, killed with SIGKILL midway and resumed; every row checked
against a run of the online supervisor done here.

Each sweep is small (30 runs); every Dask process is started here on 127.0.0.1 with a
free port and ended by its process group.
"""

from __future__ import annotations

import csv
import signal
import subprocess
import time
from pathlib import Path

import pytest
from conftest import ROOT
from dask_support import POLL, POLLS, dask_cluster, dask_processes, end, group_gone, start, sweep_argv

from lookahead_dsl import api
from lookahead_dsl.online.metrics import schedule
from lookahead_dsl.sweep import COLUMNS, TIMING

SPEC = "specs/paper_case_study.des"
ISSUE_ARGS = (SPEC, "--lookahead", "2,3,4", "--choice", "random", "--seeds", "10")


def _rows(folder: Path) -> list[dict[str, str]]:
    with open(folder / "results.csv", encoding="utf-8", newline="") as f:
        reader = csv.reader(f)
        assert tuple(next(reader)) == COLUMNS
        return [dict(zip(COLUMNS, r)) for r in reader]


def _untimed(rows):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def _sweep(*args: str) -> subprocess.CompletedProcess:
    done = subprocess.run(sweep_argv(*args), cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    return done


@pytest.fixture(scope="module")
def local(tmp_path_factory) -> list[dict[str, str]]:
    out = tmp_path_factory.mktemp("local") / "out"
    done = _sweep(*ISSUE_ARGS, "--workers", "2", "-o", str(out))
    assert "30 runs (30 run now, 0 already in" in done.stdout
    assert done.stderr == ""  # quiet when not on a terminal: no bar, no cluster logs
    return _rows(out)


def test_the_issues_sweep_gives_30_rows_in_plan_order(local):
    assert len(local) == 30
    keys = [(r["lookahead"], int(r["seed"])) for r in local]
    assert keys == [(n, s) for n in "234" for s in range(10)]
    for r in local:
        assert (
            r["spec"],
            r["robots"],
            r["attitude"],
            r["reading"],
            r["choice"],
            r["guard"],
            r["grow"],
            r["decompose"],
        ) == (SPEC, "3", "optimistic", "window", "random", "off", "0", "off")
        assert r["outcome"] in ("delivered", "blocked")
        assert float(r["decision_ms_p50"]) <= float(r["decision_ms_p99"]) <= float(r["decision_ms_max"])


def test_every_row_is_the_run_done_here(local):
    """An independent check: the same run in this process gives the row's figures."""
    model = api.load(str(ROOT / SPEC))
    for r in local:
        sup = api.OnlineSupervisor(model, n=int(r["lookahead"]), choice="random", seed=int(r["seed"]))
        run = api.run_supervisor(sup)
        assert r["outcome"] == run.outcome
        assert int(r["events"]) == run.events_fired
        assert int(r["max_sup_states"]) == run.max_supervisor_states
        if run.outcome == "delivered":
            timing = schedule(run, sup.mutex.exempt)
            assert (int(r["makespan"]), int(r["sum_of_costs"])) == (timing.makespan, timing.sum_of_costs)
            assert int(r["makespan"]) >= int(r["makespan_lower_bound"]) == 19
        else:
            assert r["makespan"] == r["sum_of_costs"] == ""
    assert {r["outcome"] for r in local} == {"delivered", "blocked"}


def test_an_existing_cluster_gives_the_same_rows(local, tmp_path):
    with dask_cluster(tmp_path) as address:
        done = _sweep(*ISSUE_ARGS, "--scheduler", address, "-o", str(tmp_path / "out"))
    assert "30 runs (30 run now" in done.stdout
    assert _untimed(_rows(tmp_path / "out")) == _untimed(local)


def test_a_sweep_killed_midway_resumes_to_the_same_rows(local, tmp_path):
    out = tmp_path / "out"
    proc = start(sweep_argv(*ISSUE_ARGS, "--workers", "1", "-o", str(out)), tmp_path / "killed.log")
    try:
        written = _wait_for_rows(out / "results.csv", proc)
    finally:
        end(proc, signal.SIGKILL)  # the sweep and its cluster, at once
    assert group_gone(proc.pid)
    assert 1 <= written < 30, f"{written} rows when killed: the kill came too late to test a resume"
    with open(out / "results.csv", "ab") as f:
        f.write(b"specs/paper_case_study.des,3,4,optimistic,win")  # a row torn by the kill
    done = _sweep(*ISSUE_ARGS, "--workers", "2", "-o", str(out))
    kept = int(done.stdout.split(" already in")[0].rsplit(", ", 1)[1])
    assert written <= kept < 30
    assert _untimed(_rows(out)) == _untimed(local)
    again = _sweep(*ISSUE_ARGS, "-o", str(out))
    assert "(0 run now, 30 already in" in again.stdout


def test_a_scheduler_lost_midway_is_said_and_the_rows_are_kept(local, tmp_path):
    out = tmp_path / "out"
    with dask_processes(tmp_path) as (address, procs):
        proc = start(sweep_argv(*ISSUE_ARGS, "--scheduler", address, "-o", str(out)), tmp_path / "lost.log")
        try:
            written = _wait_for_rows(out / "results.csv", proc)
            end(procs[0], signal.SIGKILL)  # the scheduler
            proc.wait(timeout=600)
        finally:
            end(proc, signal.SIGKILL)
    log = (tmp_path / "lost.log").read_text()
    assert proc.returncode == 1, log
    assert "error: the connection to the cluster was lost" in log and "help: run the same command again" in log
    assert "Traceback" not in log
    kept = _rows(out) if (out / "results.csv").stat().st_size else []
    assert written <= len(kept) < 30
    assert _untimed(kept) == [r for r in _untimed(local) if r in _untimed(kept)]


def _wait_for_rows(path: Path, proc: subprocess.Popen) -> int:
    """Rows in ``path`` once there is at least one (a bounded number of looks)."""
    for _ in range(10 * POLLS):
        if path.exists():
            rows = path.read_bytes().count(b"\n") - 1
            if rows >= 1:
                return rows
        assert proc.poll() is None, "the sweep ended before it could be killed"
        time.sleep(POLL / 10)
    pytest.fail("the sweep wrote no row")


def test_a_folder_of_other_arguments_is_refused(local, tmp_path):
    out = tmp_path / "out"
    _sweep(SPEC, "--lookahead", "3", "--seeds", "2", "-o", str(out))
    before = (out / "results.csv").read_bytes()
    done = subprocess.run(
        sweep_argv(SPEC, "--lookahead", "3,4", "--guard", "rescue", "--seeds", "2", "-o", str(out)),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 2
    assert (
        "holds a sweep with other arguments: --lookahead: 3 before, 3,4 now; "
        "--guard: (not given) before, rescue now" in done.stderr
    )
    assert "Traceback" not in done.stderr
    assert (out / "results.csv").read_bytes() == before
    assert len(_rows(out)) == 2 and [r["seed"] for r in _rows(out)] == ["0", "1"]


def test_a_scheduler_that_does_not_answer_is_said(tmp_path):
    from dask_support import free_port

    done = subprocess.run(
        sweep_argv(SPEC, "--scheduler", f"tcp://127.0.0.1:{free_port()}", "-o", str(tmp_path / "out")),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 1
    assert "no Dask scheduler answers at tcp://127.0.0.1:" in done.stderr and "help: start one" in done.stderr
    assert "Traceback" not in done.stderr
