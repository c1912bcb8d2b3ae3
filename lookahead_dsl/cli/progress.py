"""A tiny progress bar on stderr for work that takes more than a second.

It draws only on a terminal, only after ``delay`` seconds, from a daemon
thread (the work itself runs in the caller's thread), and erases itself
when done.  Stages report ``(stage, index, count)``.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import TextIO

WIDTH = 24


class ProgressBar:
    """``with ProgressBar() as bar: work(progress=bar.update)``."""

    def __init__(self, stream: TextIO | None = None, delay: float = 1.0, enabled: bool = True):
        self.stream = stream or sys.stderr
        self.delay = delay
        self.enabled = enabled and _isatty(self.stream)
        self.stage, self.index, self.count = "", 0, 1
        self._start = time.perf_counter()
        self._stop = threading.Event()
        self._drawn = False
        self._thread: threading.Thread | None = None

    def update(self, stage: str, index: int, count: int) -> None:
        self.stage, self.index, self.count = stage, index, max(count, 1)

    def line(self) -> str:
        """The bar as text, e.g. ``[########----------------] supervisor 2/3  1.4s``."""
        done = round(WIDTH * min(self.index, self.count) / self.count)
        elapsed = time.perf_counter() - self._start
        return f"[{'#' * done}{'-' * (WIDTH - done)}] {self.stage} {self.index}/{self.count}  {elapsed:.1f}s"

    def _run(self) -> None:
        if self._stop.wait(self.delay):
            return
        while not self._stop.is_set():
            self.stream.write("\r" + self.line() + "\x1b[K")
            self.stream.flush()
            self._drawn = True
            self._stop.wait(0.1)

    def __enter__(self) -> ProgressBar:
        self._start = time.perf_counter()
        if self.enabled:
            self._thread = threading.Thread(target=self._run, daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        if self._drawn:
            self.stream.write("\r\x1b[K")
            self.stream.flush()


def _isatty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
