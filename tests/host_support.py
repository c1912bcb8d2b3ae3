"""Shared by the host tests: running `lookahead serve`, generated robots under the
fake pybricks, and checking a run log."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TESTS = ROOT / "tests"
SPEC = "specs/paper_case_study.des"
HEADING_DEG = {"north": 0.0, "east": 90.0, "south": 180.0, "west": 270.0}
# Simulated robots run this many times faster than real time (the fake's
# "speedup"); the robots' heartbeat (simulated seconds) and the server's
# (real seconds) are scaled to match, so each side sees the other's rhythm.
SPEEDUP = 10.0
SERVER_HEARTBEAT = 0.25
ROBOT_HEARTBEAT = SERVER_HEARTBEAT * SPEEDUP


def fakes_dir() -> Path:
    """The fake pybricks package's parent folder (tests/fakes)."""
    d = TESTS / "fakes"
    if not (d / "pybricks" / "_sim.py").exists():
        pytest.fail("the fake pybricks (tests/fakes) is missing")
    return d


def load_model(spec: str = SPEC):
    from lookahead_dsl import api

    return api.load(str(ROOT / spec))


class Server:
    """`lookahead serve` in a child process, its output in files."""

    def __init__(
        self, tmp: Path, *args: str, spec: str = SPEC, name: str = "serve", cwd: Path = ROOT, limits: dict | None = None
    ) -> None:
        """``cwd``: where it runs (the spec is found from the project either way);
        ``limits``: resource limits of the child, {resource.RLIMIT_FSIZE: bytes, ...}."""
        self.out = tmp / f"{name}.out"
        self.err = tmp / f"{name}.err"
        spec = spec if (cwd / spec).exists() else str(ROOT / spec)
        cmd = [sys.executable, "-m", "lookahead_dsl", "serve", spec, *args]
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        with open(self.out, "w") as out, open(self.err, "w") as err:
            self.proc = subprocess.Popen(
                cmd, stdout=out, stderr=err, cwd=cwd, env=env, preexec_fn=_limiter(limits) if limits else None
            )
        self.port, self.view_port = self._wait_listening()

    def _wait_listening(self, timeout: float = 30.0) -> tuple[int, int | None]:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            m = re.search(
                r"listening on [^:]+:(\d+).*?(?:live view on http://[^:]+:(\d+)/)?$",
                self.out.read_text().split("\n")[0],
            )
            if m:
                return int(m.group(1)), int(m.group(2)) if m.group(2) else None
            if self.proc.poll() is not None:
                raise AssertionError("serve exited: " + self.err.read_text()[-2000:])
            time.sleep(0.05)
        raise AssertionError("serve did not start listening")

    def wait(self, timeout: float) -> int:
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise AssertionError(
                f"serve did not finish in {timeout} s; last output:\n"
                + self.out.read_text()[-3000:]
                + self.err.read_text()[-2000:]
            ) from None

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def _limiter(limits: dict):
    def apply() -> None:
        import resource

        for which, value in limits.items():
            resource.setrlimit(which, (value, value))

    return apply


def robot_pose(model, rid: int, cell: int, heading: str) -> dict:
    """The fake world's pose for robot ``rid`` standing at ``cell`` facing ``heading``."""
    wh, cell_mm = model.warehouse, model.layout.cell_mm
    task = model.robot(rid).tasks[0]
    if cell == wh.waiting:
        r, c = wh.coords(task.start)
        r -= 1
    elif cell == wh.delivery_cell:
        r, c = wh.coords(model.robot(rid).tasks[-1].goal)
        r += 1
    else:
        r, c = wh.coords(cell)
    return {"x": c * cell_mm, "y": r * cell_mm, "heading": HEADING_DEG[heading]}


def firmware(model, out: Path, port: int, transport: str | None = None) -> Path:
    """`lookahead firmware` for ``model`` with the test heartbeat, talking to ``port``."""
    from lookahead_dsl.codegen import generate_firmware

    model = replace(model, host=replace(model.host, heartbeat=ROBOT_HEARTBEAT))
    address = "00:17:E9:00:00:01" if transport == "bluetooth" else None  # the fake ignores it
    generate_firmware(model, out, transport=transport, host=address, port=port)
    return out


def start_fake_robot(program: Path, pose: dict, trace: Path, bt_port: int | None = None):
    """A generated program under the fake pybricks, as a child process."""
    env = dict(os.environ, PYTHONPATH=str(fakes_dir()))
    cfg = dict(pose, speedup=SPEEDUP, trace=str(trace), max_ms=3_600_000)
    if bt_port is not None:
        cfg["bt_port"] = bt_port
    env["FAKE_EV3"] = json.dumps(cfg)
    log = open(trace.with_suffix(".stderr"), "a")  # noqa: SIM115 - the child writes it until it exits
    return subprocess.Popen([sys.executable, str(program)], env=env, stdout=subprocess.DEVNULL, stderr=log)


def stop_all(procs) -> None:
    for p in procs:
        if p.poll() is None:
            p.kill()
    for p in procs:
        p.wait()


def read_log(path: Path) -> list[dict]:
    from lookahead_dsl.host import read_journal

    return read_journal(path) if path.exists() else []


def check_log(records: list[dict], model) -> dict:
    """Replay a run log: no two robots are ever permitted into, or stand in, one cell;
    every event fires once, on its permit's done; returns figures of the run."""
    wh = model.warehouse
    exempt = {wh.waiting, wh.delivery_cell}
    at = {r.id: wh.waiting for r in model.robots}
    flight: dict[int, dict] = {}
    seen_permits: dict[tuple[int, int], dict] = {}
    fired = []
    most_moving = 0
    for rec in records:
        kind = rec.kind
        if kind == "permit":
            key = (rec["robot"], rec["seq"])
            if key in seen_permits:
                assert seen_permits[key] == rec, f"seq reused with another move: {rec}"
                continue
            seen_permits[key] = rec
            assert rec["robot"] not in flight, f"two permits outstanding for robot {rec['robot']}"
            assert rec["from"] == at[rec["robot"]], f"permit from the wrong cell: {rec}"
            held = {c: r for r, c in at.items()} | {p["to"]: r for r, p in flight.items()}
            other = held.get(rec["to"])
            assert rec["to"] in exempt or other in (None, rec["robot"]), (
                f"robot {rec['robot']} permitted into cell {rec['to']} held by robot {other}"
            )
            flight[rec["robot"]] = rec
            most_moving = max(most_moving, len(flight))
        elif kind == "done":
            p = flight.pop(rec["robot"])
            assert p["seq"] == rec["seq"] and p["to"] == rec["cell"], rec
            at[rec["robot"]] = rec["cell"]
            fired.append(p["event"])
            cells = [c for c in at.values() if c not in exempt]
            assert len(cells) == len(set(cells)), f"two robots in one cell after {rec}"
        elif kind == "fault":
            flight.pop(rec["robot"], None)
    ends = [r for r in records if r.kind == "end"]
    return {
        "fired": fired,
        "at": at,
        "most_moving": most_moving,
        "outcome": ends[-1]["outcome"] if ends else None,
        "delivered": sorted(r for r, c in at.items() if c == wh.delivery_cell),
    }
