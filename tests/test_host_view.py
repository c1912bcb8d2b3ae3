"""The live page, checked in headless Chromium: the DOM shows each robot at the
cell the server reports, and a screenshot is kept as a test artifact."""

from __future__ import annotations

import asyncio
import json
import re
import subprocess
import tempfile
import threading
import time
import urllib.request
from html.parser import HTMLParser

from conftest import require_tool
from host_clients import SimRobot
from host_support import Server, read_log

HOLD = {1: 4, 2: 3, 3: 5}  # moves each simulated robot makes before it holds still


def chromium(binary: str, url: str, *args: str) -> subprocess.CompletedProcess:
    profile = tempfile.mkdtemp(prefix="chromium-")
    cmd = [
        binary,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
        f"--user-data-dir={profile}",
        *args,
        url,
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=90)


class RobotCells(HTMLParser):
    """robot id -> the cell its element sits in (the enclosing cell or area)."""

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str | None] = []
        self.found: dict[int, dict] = {}
        self.status: dict[str, str] = {}

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        where = a.get("data-cell") if "cell" in (a.get("class") or "").split() else None
        if a.get("id") in ("waiting", "delivered"):
            where = a["id"]
        self.stack.append(where)
        if "robot" in (a.get("class") or "").split():
            inside = next((w for w in reversed(self.stack[:-1]) if w is not None), None)
            self.found[int(a["data-robot"])] = {"data-cell": int(a["data-cell"]), "inside": inside}
        if a.get("id") == "status":
            self.status = {k: v for k, v in a.items() if k.startswith("data-")}

    def handle_endtag(self, tag):
        if self.stack:
            self.stack.pop()


def _drive(port: int, stop: threading.Event, robots: list[SimRobot]) -> None:
    async def main():
        flag = asyncio.Event()
        tasks = [asyncio.create_task(r.run(flag)) for r in robots]
        while not stop.is_set():
            await asyncio.sleep(0.05)
        flag.set()
        await asyncio.gather(*tasks, return_exceptions=True)

    asyncio.run(main())


def test_live_page_shows_each_robot_where_the_server_says(tmp_path):
    binary = require_tool("chromium")
    log = tmp_path / "run.jsonl"
    server = Server(tmp_path, "--port", "0", "--view-port", "0", "--log", str(log))
    robots = [SimRobot(k, server.port, hold=n) for k, n in HOLD.items()]
    stop = threading.Event()
    driver = threading.Thread(target=_drive, args=(server.port, stop, robots))
    driver.start()
    try:
        deadline = time.monotonic() + 30
        while sum(r.kind == "done" for r in read_log(log)) < sum(HOLD.values()):
            assert time.monotonic() < deadline, "the robots did not make their moves"
            time.sleep(0.05)
        url = f"http://127.0.0.1:{server.view_port}/"
        state = json.loads(urllib.request.urlopen(url + "state.json", timeout=5).read())
        dom = chromium(binary, url, "--virtual-time-budget=3000", "--dump-dom")
        shot = tmp_path / "live-view.png"
        chromium(binary, url, "--virtual-time-budget=3000", "--window-size=700,640", f"--screenshot={shot}")
        after = json.loads(urllib.request.urlopen(url + "state.json", timeout=5).read())
    finally:
        stop.set()
        driver.join(10)
        server.kill()
    assert state["robots"] == after["robots"], "the run moved while the page was read"
    parsed = RobotCells()
    parsed.feed(dom.stdout)
    assert parsed.found, "no robot in the page's DOM:\n" + dom.stdout[:2000] + dom.stderr[-2000:]
    for r in state["robots"]:
        got = parsed.found[r["robot"]]
        assert got["data-cell"] == r["cell"]
        want = {0: "waiting", 71: "delivered"}.get(r["cell"], str(r["cell"]))
        assert got["inside"] == want, (r, got)
    cells = {r["robot"]: r["cell"] for r in state["robots"]}
    assert all(c not in (0, 71) for c in cells.values())  # they are out on the grid
    assert parsed.status.get("data-events") == str(sum(HOLD.values()))
    assert shot.exists() and shot.stat().st_size > 2000
    assert re.match(rb"\x89PNG", shot.read_bytes()[:4])
    print(f"\nlive view: robots at {cells} in the DOM; screenshot {shot}")
