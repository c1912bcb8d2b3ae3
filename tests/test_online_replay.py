"""`lookahead render --replay`: the animated SVG and the HTML page of a run.

The SVG must be XML with one disc per robot and one keyframe per frame (every
step, and the final state after a delivery); the disabled moves it draws must
be moves of the robot's model out of its cell that the supervisor did not
enable; the HTML page must carry the trace's steps and its controls; robot n
has the colour of the grid picture; rendering twice gives the same bytes.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET

from conftest import run_cli

from lookahead_dsl import api
from lookahead_dsl.export.grid import grid_dot
from lookahead_dsl.export.palette import colour_of_robot
from lookahead_dsl.export.replay_frames import replay_frames
from lookahead_dsl.export.trace_read import trace_of_run_json
from tests.case_study import case_study

SVG = "{http://www.w3.org/2000/svg}"


def _trace(**kw) -> dict:
    return json.loads(json.dumps(api.run(case_study(), **kw).to_json(timing=False)))


def _svg(trace: dict) -> ET.Element:
    model = case_study()
    return ET.fromstring(api.render_replay(model, api.robot_models(model), trace, "svg"))


def _expected_frames(trace: dict) -> int:
    steps = trace["steps"]
    return len(steps) + (0 if steps and steps[-1]["fired"] is None else 1)


def test_svg_has_a_disc_per_robot_and_a_keyframe_per_step():
    for trace in (_trace(), _trace(choice="largest")):
        root = _svg(trace)
        frames = _expected_frames(trace)
        discs = root.findall(f".//{SVG}g[@class='robot']")
        assert sorted(int(d.get("data-robot")) for d in discs) == trace["robots"]
        assert len(root.findall(f".//{SVG}circle")) == len(trace["robots"])
        for disc in discs:
            move = disc.find(f"{SVG}animateTransform")
            values, times = move.get("values").split(";"), move.get("keyTimes").split(";")
            assert len(values) == len(times) == frames + 1  # and the loop's end
            assert disc.find(f"{SVG}circle").get("fill") == colour_of_robot(int(disc.get("data-robot")))
        assert len(root.findall(f".//{SVG}g[@class='frame']")) == frames
        assert float(root.get("data-step-seconds")) * frames > 0


def test_disc_keyframes_follow_the_trace_cells():
    trace = _trace()
    root = _svg(trace)
    disc = root.find(f".//{SVG}g[@data-robot='1']")
    values = disc.find(f"{SVG}animateTransform").get("values").split(";")
    cells = [s["state"][0] for s in trace["steps"]] + [trace["final_state"][0]]
    spots = {}
    for cell, value in zip(cells, values):
        spots.setdefault(cell, set()).add(value)
    assert all(len(v) == 1 for v in spots.values())  # one spot per cell
    assert len({next(iter(v)) for v in spots.values()}) == len(spots)  # distinct cells, distinct spots


def test_disabled_moves_are_offered_and_not_enabled():
    model = case_study()
    robots = {rm.robot: rm for rm in api.robot_models(model)}
    seen = 0
    for trace in (_trace(), _trace(choice="largest"), _trace(at=(22, 27, 26), steps=8)):
        for frame in replay_frames(list(robots.values()), trace_of_run_json(trace)):
            for rid, label, a, b in frame.disabled:
                rm = robots[rid]
                assert label not in frame.enabled and frame.cell_of(rid) == a
                assert any(
                    rm.cells[s] == a and rm.cells[rm.automaton.delta[s][label]] == b
                    for s in range(rm.automaton.num_states)
                    if label in rm.automaton.delta[s]
                )
                seen += 1
    assert seen
    halt = replay_frames(list(robots.values()), trace_of_run_json(_trace(choice="largest")))[-1]
    assert halt.enabled == () and {d[0] for d in halt.disabled} == {1, 2, 3}  # every robot stopped


def test_the_svg_draws_the_halt_step_disabled_moves():
    trace = _trace(choice="largest")
    last = _svg(trace).findall(f".//{SVG}g[@class='frame']")[-1]
    titles = [t.text for t in last.iter(f"{SVG}title")]
    assert len(titles) == 3 and all("disabled" in t for t in titles)


def test_html_holds_the_trace_and_the_controls():
    model = case_study()
    trace = _trace()
    page = api.render_replay(model, api.robot_models(model), trace, "html").decode()
    data = json.loads(re.search(r'id="replay-data">(.*?)</script>', page, re.S).group(1))
    steps = trace["steps"]
    assert len(data["frames"]) == len(steps) + 1
    for frame, step in zip(data["frames"], steps):
        for key in ("state", "robots", "supervisor_states", "enabled", "fired", "window_states"):
            assert frame[key] == step[key], key
    assert data["frames"][-1]["state"] == trace["final_state"]
    for needle in ('id="play"', 'id="slider"', "pauseAnimations", "setCurrentTime", "<svg"):
        assert needle in page
    assert "http" not in page.replace("http://www.w3.org/2000/svg", "")


def test_robot_colours_match_the_grid_picture():
    model = case_study()
    robots = api.robot_models(model)
    dot = grid_dot(model, robots)
    root = _svg(_trace())
    for rm in robots:
        colour = colour_of_robot(rm.robot)
        assert f'BGCOLOR="{colour}"><FONT COLOR="white"><B>robot {rm.robot}</B>' in dot
        disc = root.find(f".//{SVG}g[@data-robot='{rm.robot}']/{SVG}circle")
        assert disc.get("fill") == colour
    only_two = grid_dot(model, [rm for rm in robots if rm.robot == 2])
    assert f'BGCOLOR="{colour_of_robot(2)}"' in only_two and colour_of_robot(1) not in only_two


def test_rendering_twice_gives_the_same_bytes(tmp_path):
    trace = tmp_path / "t.json"
    assert run_cli("run", "specs/paper_case_study.des", "--trace", trace, "--no-timing").returncode == 0
    for suffix in ("svg", "html"):
        outs = [tmp_path / f"a.{suffix}", tmp_path / f"b.{suffix}"]
        for out in outs:
            done = run_cli("render", "specs/paper_case_study.des", "--replay", trace, "-o", out)
            assert done.returncode == 0, done.stderr
        first, second = (o.read_bytes() for o in outs)
        assert first == second
        assert str(tmp_path).encode() not in first and b"/work" not in first


def test_a_robot_arriving_during_the_run_gets_a_disc_that_appears_late():
    model = api.load("specs/warehouse_changes.des")
    trace = json.loads(json.dumps(api.run(model, attitude="optimistic").to_json(timing=False)))
    ids = sorted({r for s in trace["steps"] for r in s["robots"]})
    late = [r for r in ids if r not in trace["steps"][0]["robots"]]
    assert late  # the spec has robot 4 arrive at step 20
    root = ET.fromstring(api.render_replay(model, api.robot_models(model), trace, "svg"))
    discs = {int(d.get("data-robot")): d for d in root.findall(f".//{SVG}g[@class='robot']")}
    assert sorted(discs) == ids
    for r in late:
        shown = discs[r].find(f"{SVG}animate[@attributeName='visibility']").get("values").split(";")
        assert shown[0] == "hidden" and "visible" in shown
    legend = [t.text for t in root.iter(f"{SVG}text") if (t.text or "").startswith("robot ")]
    assert legend == [f"robot {r}" for r in ids]  # the late robot has a model, so a legend line


def test_a_late_robot_that_arrives_twice_is_replayed_with_all_its_tasks():
    from dataclasses import replace

    from lookahead_dsl.export.replay_frames import with_arrivals
    from lookahead_dsl.semantics.model import Change, Robot, Task

    model = case_study()
    first, second = Task(10, 35, 65), Task(65, 59, 68)
    model = replace(
        model,
        changes=(
            Change(step=30, kind="arrive", robot=Robot(id=4, tasks=(second,))),
            Change(step=20, kind="arrive", robot=Robot(id=4, tasks=(first,))),
        ),
    )
    robots = with_arrivals(model, api.robot_models(model))
    assert [rm.robot for rm in robots] == [1, 2, 3, 4]
    late = robots[3]
    assert {35, 59} <= set(late.cells)  # both racks, in step order: 35 before 59
    assert late.cells.index(35) < late.cells.index(59)
    assert late.cells[late.automaton.initial] == model.warehouse.waiting


def test_a_trace_of_another_warehouse_is_refused():
    """A robot the spec does not know, or a cell outside its grid, is a trace of
    another spec: a usage message, not a picture of robots off the grid."""
    model = case_study()
    for where, value, message in [
        ("robots", [1, 2, 4], "robot 4 is not in the spec"),
        ("state", [999, 0, 0], "cell 999 of robot 1 is not in the warehouse"),
    ]:
        trace = _trace(steps=4)
        trace["steps"][2][where] = value
        try:
            api.render_replay(model, api.robot_models(model), trace, "svg")
        except ValueError as exc:
            assert str(exc) == message
        else:
            raise AssertionError(f"{where} {value} was drawn")
