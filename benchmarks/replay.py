"""The replay at fleet size: 1,000 robots on the 161 x 63 MovingAI warehouse.

The trace is the synthetic but valid schedule of tests/fleet_trace.py, or
with ``--run`` a real run of the supervisor (the map imported with
``--lanes``, the importer's line, robots moving at once; about half a
minute).
Prints, in one run: the event trace's size and the time to write and read
it, its size beside the run JSON's form of the same run (one cell per robot
per step, computed, not written), the replay page's size and render time,
and the frame rate of the page playing in headless Chromium over
``--frames`` animation frames (median of ``--runs``) beside an empty page
that only counts its animation frames (the peer: what the browser gives on
this machine now), and their ratio.  Times of this process are CPU seconds
(``process_time``): the machine may be shared.

    python benchmarks/replay.py [--frames 240] [--runs 3] [--run]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from chromium_pipe import Chromium  # noqa: E402
from fleet_trace import fleet_trace  # noqa: E402

from lookahead_dsl import api  # noqa: E402
from lookahead_dsl.export.replay_render import render_replay  # noqa: E402
from lookahead_dsl.online import OnlineSupervisor  # noqa: E402
from lookahead_dsl.online.parallel import run_parallel  # noqa: E402
from lookahead_dsl.online.trace import trace_text, with_timing  # noqa: E402
from lookahead_dsl.warehouse import robot_models  # noqa: E402

DATA = ROOT / "benchmarks" / "data"
EMPTY = (
    "<!DOCTYPE html><html><body><script>window.replayStats = {drawn: 0, animationFrames: 0, event: 0};"
    "(function f(){ replayStats.drawn++; replayStats.animationFrames++; requestAnimationFrame(f); })();"
    "</script></body></html>"
)
PROBE = """new Promise(done => { let n = 0, t0 = 0, d0 = 0;
  function tick(t) { if (n === 0) { t0 = t; d0 = replayStats.drawn; }
    if (++n <= %d) requestAnimationFrame(tick); else done({ms: t - t0, drawn: replayStats.drawn - d0}); }
  requestAnimationFrame(tick); })"""


def fps(binary: str, url: str, frames: int) -> tuple[float, int]:
    """(animation frames per second, pictures drawn) over ``frames`` frames."""
    with Chromium(binary) as browser:
        browser.open(url)
        got = browser.evaluate(PROBE % frames, timeout=600)
    return frames / (got["ms"] / 1000), got["drawn"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=240)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--run", action="store_true", help="replay a run of the supervisor, not the synthetic schedule")
    args = ap.parse_args()
    binary = shutil.which("chromium")
    if binary is None:
        sys.exit("chromium is not installed")
    here = Path(tempfile.mkdtemp(prefix="replay-"))
    imported = api.import_movingai(
        str(DATA / "warehouse-10-20-10-2-1.map"), str(DATA / "warehouse-10-20-10-2-1-random-1.scen"), lanes=args.run
    )
    spec = here / "warehouse.des"
    spec.write_text(api.movingai_spec(imported), encoding="utf-8")
    model = api.load(str(spec))
    if args.run:
        sup = OnlineSupervisor(model, robot_models(model))
        run = run_parallel(sup)
        trace = run.trace
        short = sum(1 for r, s in run.state.items() if s not in sup.robot_model(r).automaton.marked)
        print(f"the supervisor's run: {run.outcome} in {run.ticks} ticks")
    else:
        trace, short = fleet_trace(model)
    n, events = len(trace.header.robots), len(trace.events)
    t0 = time.process_time()
    text = trace_text(trace)
    (here / "fleet.jsonl").write_text(text, encoding="utf-8")
    t1 = time.process_time()
    again = api.read_trace(str(here / "fleet.jsonl"), model)
    t2 = time.process_time()
    assert with_timing(again, False) == with_timing(trace, False)  # seconds are written to the microsecond
    page = render_replay(model, [], again, "html")
    t3 = time.process_time()
    (here / "replay.html").write_bytes(page)
    (here / "empty.html").write_text(EMPTY, encoding="utf-8")
    where = "the run" if args.run else "the synthetic schedule"
    print(f"{n:,} robots, {events:,} events ({short} robots short of their goal in {where})")
    print(
        f"event trace: {len(text) / 1e6:.1f} MB ({len(text) / events:.0f} bytes per event, "
        f"{len(trace.snapshots)} snapshots); write {t1 - t0:.2f} s, read and check {t2 - t1:.2f} s of CPU"
    )
    print(
        f"the run JSON form would hold {n * events / 1e6:.0f} million cells "
        f"(one per robot per step); its moves are {events * 2 / 1e6:.2f} million numbers"
    )
    print(f"replay page: {len(page) / 1e6:.2f} MB (bound 20 MB), render {t3 - t2:.2f} s of CPU")
    page_fps, empty_fps = [], []
    for _ in range(args.runs):  # interleaved, so both see the same load
        rate, drawn = fps(binary, (here / "replay.html").as_uri(), args.frames)
        page_fps.append(rate)
        empty_fps.append(fps(binary, (here / "empty.html").as_uri(), args.frames)[0])
        if drawn != args.frames:
            print(f"  the page drew {drawn} pictures in {args.frames} frames")
    p, e = statistics.median(page_fps), statistics.median(empty_fps)
    print(
        f"headless Chromium, {args.frames} animation frames, median of {args.runs}: "
        f"replay {p:.1f} fps, empty page {e:.1f} fps, ratio {p / e:.2f}"
    )


if __name__ == "__main__":
    main()
