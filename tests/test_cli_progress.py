"""Progress: the kernel's and the compiler's callbacks, and the bar on a terminal.

The commands run under a pseudo-terminal with the bar's delay and throttle
set to zero and its clock thread idle, so what it draws depends only on
what the work reports (counts), never on the machine's speed.
"""

from __future__ import annotations

import json
import os
import pty
import re
import select
import subprocess
import sys

from conftest import ROOT

from lookahead_dsl import api
from lookahead_dsl.automata import PROGRESS_EVERY, isomorph, supcon, sync
from lookahead_dsl.cli import progress
from lookahead_dsl.cli.progress import ProgressBar
from tests.case_study import case_study

# Delay and throttle zero, the clock thread asleep: a redraw per report.
_PRELUDE = (
    "import sys, lookahead_dsl.cli.progress as p; p.DELAY = 0; p.REFRESH = 0; p.CLOCK = 3600; "
    "from lookahead_dsl.cli import main; sys.exit(main(sys.argv[1:]))"
)
BAR = re.compile(r"\r([^\r\n]*?)\x1b\[K")


def _run(args, terminal=("stdout", "stderr")):
    """Run the command with the named streams on one pseudo-terminal and the
    others on pipes; (exit code, terminal bytes as text, piped stdout)."""
    master, slave = pty.openpty()
    streams = {name: (slave if name in terminal else subprocess.PIPE) for name in ("stdout", "stderr")}
    env = dict(os.environ, PYTHONPATH=str(ROOT), COLUMNS="200")
    proc = subprocess.Popen(
        [sys.executable, "-c", _PRELUDE, *args], cwd=ROOT, stdin=subprocess.DEVNULL, env=env, **streams
    )
    os.close(slave)
    screen = _read_all(master)
    piped = proc.stdout.read().decode() if proc.stdout else ""
    if proc.stderr:
        proc.stderr.read()
    proc.wait(timeout=60)
    os.close(master)
    return proc.returncode, screen, piped


def _read_all(master: int) -> str:
    """Everything written to the terminal until its writer closes it (one read
    may return only part of it)."""
    out = b""
    for _ in range(100_000):  # bounded: each pass reads one chunk or ends
        ready, _, _ = select.select([master], [], [], 60)
        if not ready:
            break
        try:
            chunk = os.read(master, 65536)
        except OSError:  # the command closed the terminal
            break
        if not chunk:
            break
        out += chunk
    return out.decode("utf-8", "replace")


def _bars(screen: str) -> list[str]:
    return [b for b in BAR.findall(screen) if b]


def test_sync_and_supcon_report_growing_counts():
    robots = [rm.automaton for rm in api.robot_models(case_study())]
    seen: list[tuple[str, int]] = []
    plant = sync(*robots, name="PLANT", progress=lambda phase, n: seen.append((phase, n)))
    counts = [n for _, n in seen]
    assert {p for p, _ in seen} == {"explore"} and counts == sorted(counts)
    assert counts[-1] == plant.num_states == 21_250
    assert len(seen) <= plant.num_states // PROGRESS_EVERY + 2
    assert isomorph(plant, sync(*robots, name="PLANT"))  # the callback changes nothing
    spec = api.compile_warehouse(case_study()).spec
    phases: list[str] = []
    sup = supcon(plant, spec, progress=lambda phase, n: phases.append(phase))
    assert phases[-2:] == ["prune", "trim"] and set(phases[:-2]) == {"explore"}
    assert isomorph(sup, supcon(plant, spec))


def test_compile_warehouse_finishes_stage_by_stage():
    ticks, built = [], []

    def finished(stage, compiled):  # what is built when each stage ends
        built.append((stage, compiled.plant is not None, compiled.spec is not None, compiled.supervisor is not None))

    api.compile_warehouse(case_study(), progress=ticks.append, finished=finished)
    assert built == [
        ("robots", False, False, False),
        ("plant", True, False, False),
        ("spec", True, True, False),
        ("supervisor", True, True, True),
    ]
    stages = [t.stage for t in ticks]
    assert stages.index("plant") > stages.index("robots") and stages[-1] == "supervisor"
    assert [t.done for t in ticks if t.stage == "robots"] == [0, 1, 2]
    assert all(t.done <= t.total for t in ticks)


def test_synth_draws_the_bar_and_prints_each_stage_as_it_finishes():
    code, screen, _ = _run(["synth", "specs/paper_case_study.des"])
    assert code == 0
    bars = _bars(screen)
    plant = [b for b in bars if re.search(r"\] plant [\d,]+/21,250 states", b)]
    counts = [int(re.search(r"plant ([\d,]+)/", b).group(1).replace(",", "")) for b in plant]
    assert len(counts) >= 3 and counts == sorted(counts) and counts[-1] == 21_250
    assert any(b.startswith("supervisor: pruning") for b in bars)
    # each stage's line comes before the next stage's first bar, the robots first
    order = [
        screen.index(s)
        for s in (
            "robots      built in",
            "] plant 0/",
            "plant          21,250 states",
            "] spec 0/",
            "spec           19,448",
            "] supervisor 0/",
            "supervisor     18,715",
        )
    ]
    assert order == sorted(order)
    # every line of the report starts on a clean line: the bar is erased first
    for name in ("robot 1 ", "plant          21,250", "spec           19,448", "supervisor     18,715"):
        assert screen[: screen.index(name)].endswith(("\r\x1b[K", "\r\n"))
    assert screen.rindex("\r\x1b[K") < screen.index("supervisor     18,715")


def test_check_shows_the_robot_models_being_built():
    code, screen, _ = _run(["check", "specs/paper_case_study.des"])
    assert code == 0
    bars = _bars(screen)
    assert "checking specs/paper_case_study.des" in bars[0]
    assert [b.split("] ")[1].split("  ")[0] for b in bars if "robot models" in b] == [
        "robot models 0/3",
        "robot models 1/3",
        "robot models 2/3",
    ]
    assert "specs/paper_case_study.des: ok (3 robots, 7x10 grid)" in screen


SMALL = """warehouse { grid 3 x 4  waiting 0  delivery 13  storage 6 }
robot 1 { start 1  item 6  goal 9 }
robot 2 { start 4  item 6  goal 12 }
mutex cells except waiting delivery
"""


def test_quiet_with_json_or_when_a_stream_is_not_a_terminal(tmp_path):
    spec = tmp_path / "small.des"
    spec.write_text(SMALL)
    code, screen, _ = _run(["synth", str(spec)])
    assert code == 0 and "\x1b[K" in screen and "] plant 0/" in screen  # on a terminal: the bar
    code, screen, _ = _run(["synth", str(spec), "--json"])
    assert code == 0 and "\x1b[K" not in screen and json.loads(screen)["plant"]["states"] > 0
    code, screen, piped = _run(["synth", str(spec)], terminal=("stderr",))
    assert code == 0 and screen == "" and "supervisor " in piped
    code, screen, _ = _run(["synth", str(spec)], terminal=("stdout",))
    assert code == 0 and "\x1b[K" not in screen and "supervisor " in screen
    code, screen, _ = _run(["check", str(spec)], terminal=("stdout",))
    assert code == 0 and "\x1b[K" not in screen and ": ok (2 robots" in screen


def test_the_bar_on_a_pseudo_terminal_and_off_it(monkeypatch):
    monkeypatch.setattr(progress, "REFRESH", 0)
    monkeypatch.setattr(progress, "CLOCK", 3600)
    master, slave = pty.openpty()
    with open(slave, "w", closefd=False) as tty, ProgressBar(tty, delay=0.0, out=tty) as bar:
        bar.update("plant", 6, 24, "states")
        bar.say("plant done")
        bar.update("supervisor", 7, 9, "states", phase="prune")
    os.close(slave)
    screen = _read_all(master)
    os.close(master)
    assert screen.startswith("\r[######------------------] plant 6/24 states  0.")
    assert "\x1b[K\r\x1b[Kplant done\r\n" in screen  # the bar erased before the line
    assert "\rsupervisor: pruning 7 states  0." in screen and screen.endswith("\r\x1b[K")
    with open(os.devnull, "w") as pipe, ProgressBar(pipe, delay=0.0, out=pipe) as bar:
        assert not bar.enabled
