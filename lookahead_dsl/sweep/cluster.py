"""Where a sweep's runs go: a Dask cluster, local or existing, behind one Client.

:func:`client` starts a ``LocalCluster`` of ``workers`` single-threaded
worker processes on the loopback interface (no dashboard) or connects to an
existing scheduler; :func:`run_jobs` sends each source's model to the
cluster once, submits every pending run, and hands the rows to ``on_row``
as they finish.
"""

from __future__ import annotations

import logging
import uuid
from contextlib import contextmanager
from typing import Any, Callable, Iterator, Sequence

import dask
from distributed import Client, LocalCluster, as_completed
from distributed.client import FutureCancelledError
from distributed.comm import CommClosedError

from .plan import Job, Source
from .task import execute

__all__ = ["ClusterLost", "SchedulerUnreachable", "client", "run_jobs"]


class SchedulerUnreachable(Exception):
    """No scheduler answers at the address given (or it is no address)."""


class ClusterLost(Exception):
    """The connection to the cluster was lost while runs were in flight."""


# A loaded machine can keep a process off the CPU for tens of seconds; Dask's
# 30 s TCP timeout would then drop a healthy connection to the scheduler.
SILENT = logging.CRITICAL + 1
PATIENCE = {"distributed.comm.timeouts.tcp": "600s", "distributed.comm.timeouts.connect": "120s"}


@contextmanager
def client(workers: int, scheduler: str | None = None, timeout: float = 30) -> Iterator[Client]:
    """A Client of the scheduler at ``scheduler`` or of a new local cluster."""
    with dask.config.set(PATIENCE), _quiet():
        if scheduler is not None:
            try:
                c = Client(scheduler, timeout=timeout, set_as_default=False)
            except (OSError, ValueError, TypeError) as exc:
                raise SchedulerUnreachable(f"no Dask scheduler answers at {scheduler} ({exc})") from None
            with _closing(c):
                yield c
            return
        # No dashboard; the scheduler's small HTTP server (health, metrics) on a free loopback port.
        quiet = {"dashboard": False, "dashboard_address": "127.0.0.1:0"}
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs=quiet,
            silence_logs=SILENT,
        )
        with _closing(cluster), _closing(Client(cluster, set_as_default=False)) as c:
            yield c


@contextmanager
def _quiet() -> Iterator[None]:
    """No log lines from Dask in this process: a lost connection is said once, by the command."""
    names = ["distributed"] + [n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]
    levels = {n: logging.getLogger(n).level for n in names}  # Dask's config sets some of them
    for n in names:
        logging.getLogger(n).setLevel(SILENT)
    try:
        yield
    finally:
        for n, level in levels.items():
            logging.getLogger(n).setLevel(level)


@contextmanager
def _closing(thing: Any) -> Iterator[Any]:
    """``thing``, closed at the end; a close that fails (a connection already lost) is logged,
    not raised: every finished row is on disk by then."""
    try:
        yield thing
    finally:
        try:
            thing.close()
        except Exception as exc:  # noqa: BLE001 (distributed raises many kinds while closing a lost comm)
            logging.getLogger(__name__).debug("closing %s: %r", type(thing).__name__, exc)


def run_jobs(
    c: Client, sources: Sequence[Source], jobs: Sequence[Job], on_row: Callable[[dict[str, str]], None]
) -> None:
    """Run ``jobs`` on ``c``'s workers; ``on_row(row)`` in the caller's thread as each ends."""
    if not jobs:
        return
    needed = sorted({j.source for j in jobs})
    models = {k: c.scatter(sources[k].model, hash=False) for k in needed}
    digests = {k: sources[k].digest for k in needed}
    token = uuid.uuid4().hex[:8]  # keys of this call only (a shared scheduler keeps others')
    futures = [c.submit(execute, models[j.source], digests[j.source], j, key=f"{j.name}-{token}") for j in jobs]
    try:
        for future in as_completed(futures, loop=c.loop):
            row = future.result()
            future.release()
            on_row(row)
    except (FutureCancelledError, CommClosedError, OSError) as exc:
        raise ClusterLost(f"the connection to the cluster was lost ({type(exc).__name__})") from None
