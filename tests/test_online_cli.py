"""``lookahead run``: the JSON contract, exit codes, --at, and golden traces.

Each golden trace (``tests/cases/online/*.trace.json``, made with
``--no-timing``) is paired with invariants that do not depend on it: no
collision in any step, the counts agree with the steps, and (for specs
without changes) every step's SUP(q) and gamma(q) agree with the kernel's
truncate + sync + supcon (a blocking guard may only narrow gamma(q)).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from conftest import check_golden, run_cli

from lookahead_dsl import api
from lookahead_dsl.online import reference_step

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "tests" / "cases" / "online"
CASE = "specs/paper_case_study.des"

GOLDEN = {
    "paper_smallest": [CASE],
    "paper_largest": [CASE, "--choice", "largest"],
    "paper_22_27_26": [CASE, "--at", "22,27,26", "--steps", "3"],
    "remark2_22_27_26_10": ["specs/paper_remark2.des", "--at", "22,27,26,10", "--steps", "2"],
    "paper_horizon_rescue": [CASE, "--reading", "horizon", "--guard", "rescue"],
    "changes_rescue": ["specs/warehouse_changes.des"],  # its own settings: optimistic, slack 2, guard rescue
}


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_golden_trace(name, update_golden):
    args = GOLDEN[name]
    out = run_cli("run", *args, "--json", "--no-timing")
    assert out.returncode in (0, 1), out.stderr
    check_golden(CASES / f"{name}.trace.json", out.stdout, update_golden)
    data = json.loads(out.stdout)
    _invariants(data, args)
    assert out.returncode == (1 if data["outcome"] == "blocked" else 0)


def _invariants(data, args):
    steps = data["steps"]
    for step in steps:
        grid = [c for c in step["state"] if c not in (0, 71)]
        assert len(grid) == len(set(grid))
        assert "seconds" not in step
        if step["fired"] is not None:
            assert step["fired"] in step["enabled"] or "rescue" in step.get("note", "")
    assert data["events_fired"] == sum(1 for s in steps if s["fired"] is not None)
    assert data["max_supervisor_states"] == max(s["supervisor_states"] for s in steps)
    if data["outcome"] == "blocked":
        assert steps[-1]["enabled"] == [] and steps[-1]["fired"] is None and data["reason"]
    model = api.load(str(ROOT / args[0]))
    settings = data["settings"]
    if model.changes or settings["grow"]:
        return
    sup = api.OnlineSupervisor(model)
    for step in steps:  # every step against the kernel; a guard may only narrow gamma(q)
        state = sup.state_at(step["state"])
        ref = reference_step(
            [sup.robot_model(r) for r in sup.robot_ids],
            state,
            settings["lookahead"],
            settings["reading"],
            settings["attitude"],
            sup.mutex,
        )
        assert ref.supervisor_states == step["supervisor_states"], step["state"]
        if settings["guard"] == "off":
            assert list(ref.enabled) == step["enabled"], step["state"]
        elif "rescue" not in step.get("note", ""):
            assert set(step["enabled"]) <= set(ref.enabled), step["state"]


def test_json_contract_at_7_4_1():
    out = run_cli("run", CASE, "--at", "7,4,1", "--steps", "1", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["outcome"] == "stopped" and data["events_fired"] == 1
    step = data["steps"][0]
    assert step["state"] == [7, 4, 1] and step["window_states"] == [7, 4, 7]
    assert step["supervisor_states"] == 101 and step["enabled"] == [15, 23, 33, 35]
    assert step["fired"] == 15 and isinstance(step["seconds"], float)


def test_human_output_and_blocked_exit():
    out = run_cli("run", CASE, "--choice", "largest")
    assert out.returncode == 1
    lines = out.stdout.splitlines()
    assert sum(1 for line in lines if " fire " in line) == 6
    assert any(line.startswith("blocked at (0,0,24) after 6 events: robots") for line in lines)
    assert any("largest SUP(q): 104" in line for line in lines)
    assert any(line.startswith("per-step time: median") for line in lines)
    assert "\r" not in out.stderr  # no progress bar off a terminal


def test_trace_file(tmp_path):
    trace = tmp_path / "t.json"
    out = run_cli("run", CASE, "--trace", trace, "--no-timing")
    assert out.returncode == 0
    data = json.loads(trace.read_text())
    assert data["outcome"] == "delivered" and data["events_fired"] == 53
    assert data["max_supervisor_states"] == 168


@pytest.mark.parametrize(
    "at, message",
    [
        ("7,4", "expected 3 cells"),
        ("7,x,1", "not a cell"),
        ("7,99,1", "not on robot 2"),
        ("4,4,1", "robots 1 and 2 are both at cell 4"),
    ],
)
def test_bad_at_is_usage_error(at, message):
    out = run_cli("run", CASE, "--at", at)
    assert out.returncode == 2 and message in out.stderr


def test_ambiguous_bare_cell_says_so():
    out = run_cli("run", "specs/warehouse_changes.des", "--at", "7,64,1")
    assert out.returncode == 2
    assert "cell 64 occurs 2 times" in out.stderr and "64:1" in out.stderr
    ok = run_cli("run", "specs/warehouse_changes.des", "--at", "7,64:1,1", "--steps", "0", "--json")
    assert ok.returncode == 0 and json.loads(ok.stdout)["outcome"] == "stopped"


def test_over_the_budget_names_the_robots_and_exits_1():
    out = run_cli("run", CASE, "--budget", "5")
    assert out.returncode == 1
    assert re.match(
        r"lookahead run: the window product of robots 1, 2 \(24 states at most\) exceeds the "
        r"budget of 5 states\nhelp: ",
        out.stderr,
    ), out.stderr
    assert run_cli("run", CASE, "--budget", "24", "--steps", "1").returncode == 0
    with pytest.raises(api.BudgetExceeded) as info:
        api.run(api.load(CASE), factor=False, budget=143)  # one product of all windows: 6 * 4 * 6
    assert info.value.budget == 143 and "robots 1, 2, 3 (144 states at most)" in str(info.value)
    assert api.run(api.load(CASE), factor=False, budget=144, steps=1).outcome == "stopped"
