"""A plain DES library: automata, products, truncation, synthesis, checks.

It knows nothing of the DSL and imports nothing from the rest of the
package.  Operations carry TCT's names: ``sync``, ``meet``, ``trim``,
``selfloop``, ``allevents``, ``supcon``, ``condat``, ``nonconflict``,
``isomorph``; plus the paper's truncation ``truncate`` (f^N(G, q)).
"""

from .automaton import Automaton, Event
from .product import PROGRESS_EVERY, BudgetExceeded, Progress, meet, product_size, sync, union_events
from .structure import (
    MAX_TCT_LABEL,
    allevents,
    coreachable,
    parity_renumbering,
    predecessors,
    reachable,
    relabel,
    selfloop,
    subautomaton,
    trim,
)
from .synthesis import condat, is_controllable, supcon, uncontrollable_disablements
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
    "condat",
    "coreachable",
    "is_controllable",
    "is_nonblocking",
    "isomorph",
    "meet",
    "parity_renumbering",
    "MAX_TCT_LABEL",
    "nonconflict",
    "predecessors",
    "product_size",
    "reachable",
    "relabel",
    "selfloop",
    "subautomaton",
    "supcon",
    "sync",
    "trim",
    "truncate",
    "uncontrollable_disablements",
    "union_events",
]
