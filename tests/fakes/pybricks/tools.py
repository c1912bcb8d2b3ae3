"""Fake pybricks.tools: wait() advances the simulated world's time."""

from . import _sim


def wait(time):
    _sim.world().advance(time)


class StopWatch:
    def __init__(self):
        self._start = _sim.world().now
        self._paused_at = None

    def time(self):
        now = self._paused_at if self._paused_at is not None else _sim.world().now
        return int(now - self._start)

    def pause(self):
        if self._paused_at is None:
            self._paused_at = _sim.world().now

    def resume(self):
        if self._paused_at is not None:
            self._start += _sim.world().now - self._paused_at
            self._paused_at = None

    def reset(self):
        self._start = _sim.world().now
        if self._paused_at is not None:
            self._paused_at = self._start
