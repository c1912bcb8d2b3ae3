"""A sweep's folder: its arguments, and results.csv written row by row.

``DIR/sweep.json`` holds the arguments of the sweep that made the folder; a
later call with other arguments is refused (:class:`SweepRefused`, naming
what differs).  While the sweep runs, each finished row is appended to
``DIR/results.csv`` and flushed to disk at once, so a killed sweep loses at
most the runs in flight; a row cut short by the kill is dropped when the
folder is opened again.  At the end the file is rewritten in the plan's
order (one atomic rename), so the same sweep gives the same file however its
runs finished.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Iterable, Sequence

from .plan import COLUMNS, KEY, SweepArgs, differences

__all__ = ["ResultStore", "SweepRefused"]

ARGS_FILE = "sweep.json"
RESULTS_FILE = "results.csv"


class SweepRefused(Exception):
    """The folder holds another sweep (or results of none)."""


class ResultStore:
    """``with ResultStore(folder, args) as store: store.done; store.append(row)``."""

    def __init__(self, folder: Path, args: SweepArgs) -> None:
        self.folder = Path(folder)
        self.args = args
        self.results = self.folder / RESULTS_FILE
        self.done: dict[tuple[str, ...], dict[str, str]] = {}
        self._file: io.TextIOWrapper | None = None

    def __enter__(self) -> ResultStore:
        self.folder.mkdir(parents=True, exist_ok=True)
        self._claim()
        self.done = self._read()
        self._file = open(self.results, "a", encoding="utf-8", newline="")
        if self._file.tell() == 0:
            self._write_line(COLUMNS)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def append(self, row: dict[str, str]) -> None:
        """Write one finished run, durably."""
        self._write_line([row[c] for c in COLUMNS])
        self.done[tuple(row[k] for k in KEY)] = row

    def finish(self, order: Iterable[tuple[str, ...]]) -> list[dict[str, str]]:
        """Rewrite results.csv with the rows of ``order`` (keys), in that order."""
        rows = [self.done[k] for k in order if k in self.done]
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(COLUMNS)
        writer.writerows([r[c] for c in COLUMNS] for r in rows)
        write_atomic(self.results, buf.getvalue())
        return rows

    # -- internals --------------------------------------------------------------

    def _claim(self) -> None:
        """Check the folder's arguments against ours, or write ours."""
        path = self.folder / ARGS_FILE
        if not path.exists():
            if self.results.exists():
                raise SweepRefused(f"{self.folder} has a {RESULTS_FILE} but no {ARGS_FILE}: it is not a sweep's folder")
            write_atomic(path, json.dumps(self.args.to_json(), indent=1, sort_keys=True) + "\n")
            return
        try:
            old = SweepArgs.from_json(json.loads(path.read_text(encoding="utf-8")))
        except (ValueError, TypeError) as exc:
            raise SweepRefused(f"{path} cannot be read ({exc})") from None
        diff = differences(old, self.args)
        if diff:
            raise SweepRefused(f"{self.folder} holds a sweep with other arguments: " + "; ".join(diff))

    def _read(self) -> dict[tuple[str, ...], dict[str, str]]:
        """The complete rows already written; a torn last line is cut off."""
        if not self.results.exists():
            return {}
        data = self.results.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):
            with open(self.results, "r+b") as f:
                f.truncate(end)
        rows = list(csv.reader(io.StringIO(data[:end].decode("utf-8", errors="replace"))))
        if rows and tuple(rows[0]) != COLUMNS:
            raise SweepRefused(f"{self.results} has another header than a sweep's")
        done = {}
        for values in rows[1:]:
            if len(values) == len(COLUMNS):
                row = dict(zip(COLUMNS, values))
                done[tuple(row[k] for k in KEY)] = row
        return done

    def _write_line(self, values: Sequence[str]) -> None:
        assert self._file is not None
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(values)
        self._file.write(buf.getvalue())
        self._file.flush()
        os.fsync(self._file.fileno())


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and one rename."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
