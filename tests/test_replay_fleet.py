"""The replay at fleet size: 1,000 robots on the 161 x 63 MovingAI warehouse.

The online supervisor does not run 1,000 robots in test time yet, so the
trace is the synthetic but valid schedule of tests/fleet_trace.py (one robot
per cell, checked from the trace alone).  The page must stay under 20 MB,
draw no cell numbers, and keep up with the display in headless Chromium:
over a fixed number of animation frames it draws a picture in every one and
advances its events at its set pace.  The frame rate itself is a benchmark
figure (benchmarks/replay.py), not asserted here.
"""

from __future__ import annotations

import base64
import json

import pytest
from chromium_pipe import Chromium
from conftest import ROOT, require_tool
from fleet_trace import cells_are_exclusive, fleet_trace

from lookahead_dsl import api
from lookahead_dsl.cli import main
from lookahead_dsl.online.trace import trace_text

DATA = ROOT / "benchmarks" / "data"
MAP, SCEN = DATA / "warehouse-10-20-10-2-1.map", DATA / "warehouse-10-20-10-2-1-random-1.scen"
FRAMES = 240  # animation frames the page is watched for
MAX_PAGE_BYTES = 20 * 1000 * 1000

# The braces are JavaScript's, so the count goes in by replace().
PROBE = """new Promise(done => { let n = 0, d0 = 0, e0 = 0, a0 = 0;
  function tick() {
    if (n === 0) { d0 = replayStats.drawn; e0 = replayStats.event; a0 = replayStats.animationFrames; }
    if (++n <= FRAMES_HERE) requestAnimationFrame(tick);
    else done({drawn: replayStats.drawn - d0, events: replayStats.event - e0,
               pageFrames: replayStats.animationFrames - a0}); }
  requestAnimationFrame(tick); })""".replace("FRAMES_HERE", str(FRAMES))


def _replayed(here, *import_options):
    """The map imported with ``import_options``, a fleet trace of it and its replay page."""
    spec = here / "warehouse.des"
    assert main(["import", "movingai", str(MAP), str(SCEN), *import_options, "-o", str(spec)]) == 0
    model = api.load(str(spec))
    trace, short = fleet_trace(model)
    path = here / "fleet.jsonl"
    path.write_text(trace_text(trace), encoding="utf-8")
    page = here / "replay.html"
    assert main(["render", str(spec), "--replay", str(path), "-o", str(page)]) == 0
    return {"model": model, "trace": trace, "short": short, "file": path, "page": page, "spec": spec}


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    return _replayed(tmp_path_factory.mktemp("fleet"))


def test_the_fleet_trace_is_valid_and_reads_back(fleet):
    model, trace = fleet["model"], fleet["trace"]
    w = model.warehouse
    assert len(trace.header.robots) == 1000 and len(trace.events) > 50_000
    assert cells_are_exclusive(trace, {w.waiting, w.delivery_cell})
    assert api.read_trace(str(fleet["file"]), model) == trace
    entered = {e.robot for e in trace.events if e.source == w.waiting}
    assert len(entered) >= 900, f"only {len(entered)} robots came onto the grid"
    assert fleet["short"] < 500  # robots the schedule could not bring to their goal


def test_the_page_is_small_and_draws_no_cell_numbers(fleet):
    page = fleet["page"].read_bytes()
    assert len(page) <= MAX_PAGE_BYTES, f"{len(page):,} bytes"
    text = page.decode("utf-8")
    assert "<canvas" in text and "<svg" not in text and "<text" not in text
    # the canvas is written on only for the arrows of one-way lanes, and this map has none
    assert text.count("fillText") == 1 and "bctx.fillText(a[0], a[1], a[2])" in text
    assert '"laneArrows":[]' in text


def test_the_page_of_a_map_with_lanes_draws_an_arrow_per_run(tmp_path):
    from lookahead_dsl.export.lanes import lane_runs

    done = _replayed(tmp_path, "--robots", "50", "--lanes")
    model, text = done["model"], done["page"].read_text(encoding="utf-8")
    data = json.loads(text.split('<script type="application/json" id="replay-data">', 1)[1].split("</script>", 1)[0])
    runs = lane_runs(model.warehouse)
    assert len(data["laneArrows"]) == len(runs) > 100
    assert sum(data["lanes"][1::2]) == len({c for lane in model.warehouse.lanes for c in lane.cells})


def test_an_svg_replay_at_fleet_size_is_a_usage_error(fleet, tmp_path, capsys):
    out = tmp_path / "r.svg"
    assert main(["render", str(fleet["spec"]), "--replay", str(fleet["file"]), "-o", str(out)]) == 2
    assert ".html" in capsys.readouterr().err and not out.exists()


def test_the_page_keeps_up_with_the_display(fleet, tmp_path):
    binary = require_tool("chromium")
    with Chromium(binary) as browser:
        browser.open(fleet["page"].as_uri())
        assert browser.evaluate("new Promise(r => requestAnimationFrame(() => r(document.readyState)))") == "complete"
        speed = browser.evaluate("JSON.parse(document.getElementById('replay-data').textContent).speed")
        seen = browser.evaluate(PROBE, timeout=120)
        shot = browser.call("Page.captureScreenshot", format="png")["data"]
        (tmp_path / "fleet-replay.png").write_bytes(base64.b64decode(shot))
    # the page drew in every animation frame and played at its pace
    assert seen["pageFrames"] == FRAMES and seen["drawn"] == FRAMES, seen
    assert seen["events"] == speed * FRAMES, seen
