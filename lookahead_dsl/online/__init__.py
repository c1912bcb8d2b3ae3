"""The online limited-lookahead supervisor (the paper's section 2 and 3.3).

Public entry points: :class:`OnlineSupervisor` (``decide``, ``step``,
``pair_safe``, ``completion``), :func:`run_model`, :func:`closed_loop` and the records
:class:`Decision`, :class:`Run`, :class:`Step`, :class:`Settings`; the typed
event trace :class:`Trace` (:mod:`.trace`) with its :class:`TraceBuilder`.
"""

from .baseline import ChungBaseline, reference_step
from .blocking import Completion
from .run import Run, Step, closed_loop, run_model, run_supervisor
from .settings import Settings
from .supervisor import Decision, OnlineSupervisor
from .trace import End, Event, Header, Snapshot, Trace, TraceBuilder, trace_text

__all__ = [
    "ChungBaseline",
    "Completion",
    "Decision",
    "OnlineSupervisor",
    "Run",
    "Settings",
    "Step",
    "End",
    "Event",
    "Header",
    "Snapshot",
    "Trace",
    "TraceBuilder",
    "trace_text",
    "closed_loop",
    "reference_step",
    "run_model",
    "run_supervisor",
]
