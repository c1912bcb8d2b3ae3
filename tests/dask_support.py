"""A Dask scheduler and workers on 127.0.0.1 for the sweep tests, and sweeps as child processes.

Every process is started in its own session and ended by its process group
(its own children included), whatever the test did.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from conftest import ROOT

DASK = Path(sys.executable).with_name("dask")
POLLS = 1200  # waits of POLL seconds for a process to come up or write a row
POLL = 0.05


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def child_env() -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("COLUMNS", None)
    return env


def start(argv: list[str], log: Path) -> subprocess.Popen:
    with open(log, "wb") as out:  # the child keeps its own descriptor
        return subprocess.Popen(
            argv,
            cwd=ROOT,
            env=child_env(),
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )


def end(proc: subprocess.Popen, sig: int = signal.SIGTERM) -> None:
    """Signal ``proc``'s process group, then make sure it is gone."""
    for s in (sig, signal.SIGKILL):
        try:
            os.killpg(proc.pid, s)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=20)
            break
        except subprocess.TimeoutExpired:
            continue
    group_gone(proc.pid)


def group_gone(pgid: int) -> bool:
    """True once no process of group ``pgid`` is left (a bounded number of looks)."""
    for _ in range(POLLS):
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(POLL)
    return False


@contextmanager
def dask_cluster(tmp: Path, workers: int = 2) -> Iterator[str]:
    """``tcp://127.0.0.1:PORT`` of a ``dask scheduler`` with ``workers`` ``dask worker``s."""
    with dask_processes(tmp, workers) as (address, _):
        yield address


@contextmanager
def dask_processes(tmp: Path, workers: int = 2) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """The address and the processes (the scheduler first) of a cluster as :func:`dask_cluster`."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [
        start(
            [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            tmp / "scheduler.log",
        )
    ]
    try:
        for k in range(workers):
            procs.append(
                start(
                    [
                        str(DASK),
                        "worker",
                        address,
                        "--host",
                        "127.0.0.1",
                        "--nthreads",
                        "1",
                        "--no-dashboard",
                        "--local-directory",
                        str(tmp / f"worker{k}"),
                        "--name",
                        f"w{k}",
                    ],
                    tmp / f"worker{k}.log",
                )
            )
        _wait_for_workers(address, workers)
        yield address, procs
    finally:
        for p in reversed(procs):
            end(p)


def _wait_for_workers(address: str, count: int) -> None:
    from distributed import Client

    with Client(address, timeout=60) as c:
        c.wait_for_workers(count, timeout=120)


def sweep_argv(*args: str) -> list[str]:
    return [sys.executable, "-m", "lookahead_dsl", "sweep", *args]
