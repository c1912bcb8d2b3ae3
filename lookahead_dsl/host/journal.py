"""The run log: one JSON object per line, appended and flushed before it takes effect.

Records that change the run (``permit``, ``ack``, ``done``, ``fault``,
``silent``, ``remove``, ``change``, ``start``, ``end``) are written,
flushed and ``fsync``'d before the server acts on them, so that
``lookahead serve --resume`` replays exactly what happened.  Records that
only tell (``hello``, ``rejected``) are flushed but not synced.  A line
torn by a crash (the last one, without its newline) is ignored on reading.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterator

DURABLE = frozenset({"start", "permit", "ack", "done", "fault", "silent", "remove", "change", "end"})


class Journal:
    """An append-only run log.  ``path`` None keeps records in memory only."""

    def __init__(self, path: str | os.PathLike | None, fresh: bool = True) -> None:
        self.path = Path(path) if path is not None else None
        self.records = 0
        self._file = None
        if self.path is not None:
            if fresh and self.path.exists():
                self.path.unlink()
            self._file = open(self.path, "ab")
            self._fix_torn_tail()

    def _fix_torn_tail(self) -> None:
        """Cut a last line without newline (a crash mid-write) so appends stay whole."""
        assert self.path is not None and self._file is not None
        size = self.path.stat().st_size
        if size == 0:
            return
        with open(self.path, "rb") as f:
            data = f.read()
        keep = data.rfind(b"\n") + 1
        if keep != size:
            os.truncate(self.path, keep)

    def append(self, record: dict[str, Any]) -> None:
        """Write one record; durable kinds are synced to disk before returning."""
        self.records += 1
        if self._file is None:
            return
        self._file.write((json.dumps(record, sort_keys=True) + "\n").encode("utf-8"))
        self._file.flush()
        if record.get("kind") in DURABLE:
            os.fsync(self._file.fileno())

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def read_journal(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Every whole record of a run log, in order."""
    return list(iter_journal(path))


def iter_journal(path: str | os.PathLike) -> Iterator[dict[str, Any]]:
    data = Path(path).read_bytes()
    for line in data.split(b"\n"):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except ValueError:
            continue  # a torn line
        if isinstance(rec, dict):
            yield rec
