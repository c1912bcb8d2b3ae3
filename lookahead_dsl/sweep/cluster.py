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
from typing import Callable, Iterator, Sequence

from distributed import Client, LocalCluster, as_completed

from .plan import Job, Source
from .task import execute

__all__ = ["SchedulerUnreachable", "client", "run_jobs"]


class SchedulerUnreachable(Exception):
    """No scheduler answers at the address given (or it is no address)."""


@contextmanager
def client(workers: int, scheduler: str | None = None, timeout: float = 30) -> Iterator[Client]:
    """A Client of the scheduler at ``scheduler`` or of a new local cluster."""
    if scheduler is not None:
        try:
            c = Client(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, ValueError, TypeError) as exc:
            raise SchedulerUnreachable(f"no Dask scheduler answers at {scheduler} ({exc})") from None
        with c:
            yield c
        return
    # No dashboard; the scheduler's small HTTP server (health, metrics) on a free loopback port.
    quiet = {"dashboard": False, "dashboard_address": "127.0.0.1:0"}
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, scheduler_kwargs=quiet, silence_logs=logging.ERROR) as cluster:
        with Client(cluster, set_as_default=False) as c:
            yield c


def run_jobs(c: Client, sources: Sequence[Source], jobs: Sequence[Job],
             on_row: Callable[[dict[str, str]], None]) -> None:
    """Run ``jobs`` on ``c``'s workers; ``on_row(row)`` in the caller's thread as each ends."""
    if not jobs:
        return
    needed = sorted({j.source for j in jobs})
    models = {k: c.scatter(sources[k].model, hash=False) for k in needed}
    digests = {k: sources[k].digest for k in needed}
    token = uuid.uuid4().hex[:8]  # keys of this call only (a shared scheduler keeps others')
    futures = [c.submit(execute, models[j.source], digests[j.source], j, key=f"{j.name}-{token}")
               for j in jobs]
    for future in as_completed(futures, loop=c.loop):
        row = future.result()
        future.release()
        on_row(row)
