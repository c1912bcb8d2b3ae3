"""Sweeps: every combination of the settings over specs, instances and seeds,
run on a Dask cluster (local or existing), with tables and plots.

Public entry points: :class:`SweepArgs` (what a sweep's results depend on),
:func:`load_sources`, :func:`run_sweep`, :class:`SweepRefused` and :class:`SchedulerUnreachable`; the
columns of results.csv are :data:`COLUMNS` (:data:`TIMING` the ones that
depend on the machine).  docs/online.md describes the command.
"""

from .cluster import SchedulerUnreachable
from .plan import AXES, COLUMNS, KEY, TIMING, WORDS, SweepArgs
from .store import SweepRefused
from .sweep import SweepResult, load_sources, run_sweep

__all__ = ["AXES", "COLUMNS", "KEY", "TIMING", "WORDS", "SchedulerUnreachable", "SweepArgs", "SweepRefused", "SweepResult",
           "load_sources", "run_sweep"]
