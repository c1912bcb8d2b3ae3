"""A plain DES library: automata, products, truncation, synthesis, checks.

It knows nothing of the DSL and imports nothing from the rest of the
package.  Operations carry TCT's names: ``sync``, ``meet``, ``trim``,
``selfloop``, ``allevents``, ``supcon``, ``condat``, ``nonconflict``,
``isomorph``, ``project``, ``minstate``, ``complement``, ``supnorm``, ``supreduce``, ``natobs``; plus the paper's
truncation ``truncate`` (f^N(G, q)).
"""

from .automaton import Automaton, Event
from .minimize import minstate
from .normality import supnorm
from .observer import natobs, observer_violation
from .product import PROGRESS_EVERY, BudgetExceeded, Progress, meet, product_size, sync, union_events
from .projection import project
from .reduction import supreduce
from .structure import (
    MAX_TCT_LABEL,
    allevents,
    complement,
    coreachable,
    non_trim_states,
    parity_renumbering,
    predecessors,
    reachable,
    relabel,
    selfloop,
    subautomaton,
    trim,
)
from .synthesis import condat, is_controllable, missing_events, supcon, uncontrollable_disablements
from .truncation import Truncation, truncate
from .verification import is_nonblocking, isomorph, nonconflict

__all__ = [
    "Automaton",
    "Event",
    "BudgetExceeded",
    "PROGRESS_EVERY",
    "Progress",
    "Truncation",
    "allevents",
    "complement",
    "condat",
    "coreachable",
    "is_controllable",
    "is_nonblocking",
    "isomorph",
    "meet",
    "minstate",
    "natobs",
    "observer_violation",
    "missing_events",
    "parity_renumbering",
    "MAX_TCT_LABEL",
    "non_trim_states",
    "nonconflict",
    "predecessors",
    "project",
    "product_size",
    "reachable",
    "relabel",
    "selfloop",
    "subautomaton",
    "supcon",
    "supnorm",
    "supreduce",
    "sync",
    "trim",
    "truncate",
    "uncontrollable_disablements",
    "union_events",
]
