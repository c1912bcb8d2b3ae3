"""What the server sends or closes, held until the records it depends on are durable.

The server logs a record and goes on deciding; whatever it then sends or
closes (:meth:`Outbox.later`) waits while a record that changes the run is
not yet synced.  One commit per turn of the event loop (``call_soon``)
writes and syncs the log's batch and then lets out, in order, what waited:
a group commit, so a permit never leaves before its record is on disk and
the records of many reports share one ``fsync``.  After a failed commit
nothing waiting leaves, and ``on_failure`` is told once.
"""

from __future__ import annotations

import asyncio
from typing import Callable

from .journal import Journal, JournalFailed


class Outbox:
    """The gate between the server's decisions and the network (see the module)."""

    def __init__(self, journal: Journal, on_failure: Callable[[OSError], None]) -> None:
        self.journal = journal
        self.on_failure = on_failure
        self.failure: OSError | None = None
        self.syncs = 0  # commits that synced the log
        self._waiting: list[Callable[[], None]] = []
        self._due = False

    def later(self, op: Callable[[], None]) -> None:
        """Run ``op`` (a send, a close) once what was logged before it is durable."""
        if self.failure is not None:
            return
        if self._waiting or self.journal.unsynced:
            self._waiting.append(op)
            self.schedule()
        else:
            op()

    def schedule(self) -> None:
        """A commit at the end of this turn of the event loop."""
        if not self._due:
            self._due = True
            asyncio.get_running_loop().call_soon(self.commit)

    def commit(self) -> None:
        """Write and sync the batch, then let out what waited for it."""
        self._due = False
        if self.failure is not None:
            return
        try:
            self.syncs += self.journal.unsynced
            self.journal.commit()
        except JournalFailed as exc:
            self.failure = exc
            self._waiting.clear()
            self.on_failure(exc)
            return
        ops, self._waiting = self._waiting, []
        for op in ops:
            op()
