"""Sweeps: every combination of the settings over specs, instances and seeds,
run on a Dask cluster (local or existing), with tables and plots.

Public entry points: :class:`SweepArgs` (what a sweep's results depend on),
:func:`load_sources`, :func:`run_sweep`, :class:`SweepRefused`, :class:`SchedulerUnreachable` and :class:`ClusterLost`; the
columns of results.csv are :data:`COLUMNS` (:data:`TIMING` the ones that
depend on the machine).  docs/online.md describes the command.
"""

from .cluster import ClusterLost, SchedulerUnreachable
from .plan import AXES, COLUMNS, KEY, TIMING, WORDS, SweepArgs
from .store import SweepRefused
from .sweep import SweepResult, load_sources, run_sweep

__all__ = [
    "AXES",
    "ClusterLost",
    "COLUMNS",
    "KEY",
    "TIMING",
    "WORDS",
    "SchedulerUnreachable",
    "SweepArgs",
    "SweepRefused",
    "SweepResult",
    "load_sources",
    "run_sweep",
]
