"""A robot model as the online supervisor reads it.

The warehouse compiler's :class:`~lookahead_dsl.warehouse.robots.RobotModel`
is one; :class:`RobotAutomaton` names only what the supervisor, the
completion guard, the changes and the host read from it, so that mypy checks
those readers and a model built some other way needs only these members.
"""

from __future__ import annotations

from typing import Iterable, Mapping, Protocol, Sequence

from ..automata import Automaton


class RobotAutomaton(Protocol):
    """One robot's automaton with the cell of every state.

    - ``robot``: the robot id;
    - ``automaton``: its automaton (initial state the waiting area or the
      cell it resumes at; the marker state is the delivery);
    - ``cells[s]``: the cell of state ``s``;
    - ``direction[label]``: the heading of move event ``label``.
    """

    @property
    def robot(self) -> int: ...

    @property
    def automaton(self) -> Automaton: ...

    @property
    def cells(self) -> Sequence[int]: ...

    @property
    def direction(self) -> Mapping[int, str]: ...

    def state_of(self, cell: int, occurrence: int | None = None) -> int:
        """The state of ``cell`` (its ``occurrence``-th along the tasks);
        ``ValueError`` when there is none or a bare cell is ambiguous."""
        ...


def initial_state(rm: RobotAutomaton) -> int:
    """The state the robot starts in (a robot's automaton is never empty)."""
    s = rm.automaton.initial
    if s is None:
        raise ValueError(f"robot {rm.robot}'s automaton has no states")
    return s


# The robot models a supervisor is given: by robot id, or listed.
RobotModels = Mapping[int, RobotAutomaton] | Iterable[RobotAutomaton]

# Where a robot starts: a cell, "cell:n" or (cell, n) for its n-th occurrence
# along its tasks (OnlineSupervisor.state_at).
Placement = int | str | tuple[int, int]
