"""A progress line on stderr for work that takes more than a second.

It draws only when both stdout and stderr are terminals (never into a file,
a pipe or a ``--json`` report), only after ``delay`` seconds, and erases
itself when done.  The work runs in the caller's thread and reports with
:meth:`ProgressBar.update` (or :meth:`ProgressBar.tick` for the warehouse
compiler's ticks); a daemon thread keeps the clock on the line moving while
a stage is busy.  Lines of output go through :meth:`ProgressBar.say`, which
takes the bar off the terminal's last line before printing.

    [##########--------------] plant 212,992/425,000 states  3.1s
    supervisor: pruning 349,405 states  12.4s
"""

from __future__ import annotations

import shutil
import sys
import threading
import time
from typing import Any, TextIO

WIDTH = 24
DELAY = 1.0  # seconds before the bar first shows
REFRESH = 0.1  # at most one redraw per REFRESH seconds as the work reports
CLOCK = 0.2  # seconds between redraws of a busy stage's clock
PHASES = {"prune": "pruning", "trim": "trimming"}


class ProgressBar:
    """``with ProgressBar() as bar: work(progress=bar.update)``."""

    def __init__(
        self, stream: TextIO | None = None, delay: float | None = None, enabled: bool = True, out: TextIO | None = None
    ):
        self.stream = stream or sys.stderr
        self.out = out or sys.stdout
        self.delay = DELAY if delay is None else delay
        self.enabled = enabled and _isatty(self.stream) and _isatty(self.out)
        self.stage, self.done, self.unit, self.phase = "", 0, "", ""
        self.total: int | None = None
        self._start = time.perf_counter()
        self._last = float("-inf")
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._drawn = False
        self._thread: threading.Thread | None = None

    def update(self, stage: str, done: int = 0, total: int | None = None, unit: str = "", phase: str = "") -> None:
        """Where the work stands: ``done`` of ``total`` (None: unknown) ``unit``."""
        self.stage, self.done, self.total, self.unit, self.phase = stage, done, total, unit, phase
        if self.enabled and time.perf_counter() - self._last >= REFRESH:
            self._draw()

    def tick(self, t: Any) -> None:
        """A :class:`~lookahead_dsl.warehouse.plant.Tick` of the warehouse compiler."""
        self.update(t.stage, t.done, t.total, t.unit, t.phase)

    def say(self, text: str, file: TextIO | None = None) -> None:
        """Print a line of output (to stdout, or ``file``) with the bar out of its way."""
        with self._lock:
            self._erase()
            print(text, file=file or self.out, flush=True)

    def line(self) -> str:
        """The bar as text, e.g. ``[########----------------] plant 212,992/425,000 states  1.4s``."""
        elapsed = f"  {time.perf_counter() - self._start:.1f}s"
        unit = f" {self.unit}" if self.unit else ""
        if self.phase in PHASES:
            return f"{self.stage}: {PHASES[self.phase]} {self.done:,}{unit}{elapsed}"
        if self.total:
            done = round(WIDTH * min(self.done, self.total) / self.total)
            bar = f"[{'#' * done}{'-' * (WIDTH - done)}] "
            return f"{bar}{self.stage} {self.done:,}/{self.total:,}{unit}{elapsed}"
        count = f" {self.done:,}{unit}" if self.done else ""
        return f"{self.stage}{count}{elapsed}"

    def _draw(self) -> None:
        if time.perf_counter() - self._start < self.delay:
            return
        with self._lock:
            if self._stop.is_set():
                return
            width = shutil.get_terminal_size((80, 24)).columns - 1
            self.stream.write("\r" + self.line()[:width] + "\x1b[K")
            self.stream.flush()
            self._drawn = True
            self._last = time.perf_counter()

    def _erase(self) -> None:
        if self._drawn:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self._drawn = False

    def _run(self) -> None:
        while not self._stop.wait(CLOCK):
            if self.stage:
                self._draw()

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
        with self._lock:
            self._erase()


def _isatty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
