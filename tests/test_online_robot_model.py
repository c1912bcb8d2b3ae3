"""The supervisor reads a robot model through the RobotAutomaton protocol only
(docs/online.md): a model built some other way, with just those members,
gives the same run as the warehouse compiler's."""

from __future__ import annotations

from dataclasses import replace

import pytest

from lookahead_dsl import api
from lookahead_dsl.automata import Automaton
from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from lookahead_dsl.online.changes import ChangeApplier
from lookahead_dsl.semantics.model import Change
from tests.case_study import case_study


class BareRobot:
    """A robot model with the protocol's members and nothing else (no tasks,
    occurrences or parts: what only the compiler's own replanning reads)."""

    def __init__(self, robot: int, automaton: Automaton, cells: list[int], direction: dict[int, str]) -> None:
        self.robot, self.automaton, self.cells, self.direction = robot, automaton, cells, direction

    def state_of(self, cell: int, occurrence: int | None = None) -> int:
        found = [s for s, c in enumerate(self.cells) if c == cell]
        if len(found) != 1 or occurrence not in (None, 1):
            raise ValueError(f"cell {cell} is not once on robot {self.robot}'s paths")
        return found[0]


def _bare(model):
    return [BareRobot(rm.robot, rm.automaton, list(rm.cells), dict(rm.direction)) for rm in api.robot_models(model)]


@pytest.mark.parametrize("reading", ["window", "horizon"])
def test_a_bare_robot_model_gives_the_compilers_run(reading):
    model = case_study()
    ours = run_supervisor(OnlineSupervisor(model, _bare(model), reading=reading, guard="rescue"))
    theirs = run_supervisor(OnlineSupervisor(model, reading=reading, guard="rescue"))
    assert ours.outcome == theirs.outcome == "delivered"
    assert [s.fired for s in ours.steps] == [s.fired for s in theirs.steps]
    assert [s.supervisor_states for s in ours.steps] == [s.supervisor_states for s in theirs.steps]


def test_starting_cells_are_read_through_state_of():
    model = case_study()
    sup = OnlineSupervisor(model, {rm.robot: rm for rm in _bare(model)})
    assert sup.cells(sup.state_at([7, 4, 1])) == (7, 4, 1)
    with pytest.raises(ValueError, match="robot 1"):
        sup.state_at([999, 4, 1])


def test_replanning_a_bare_model_is_refused_by_name():
    """Blocking a cell replans the robots that could enter it; only the
    compiler's RobotModel carries what replanning reads."""
    model = replace(case_study(), changes=(Change(step=0, kind="block", cell=54),))
    sup = OnlineSupervisor(model, _bare(model))
    with pytest.raises(TypeError, match="only a warehouse robot model can be replanned, not BareRobot"):
        ChangeApplier(sup, model.changes).apply(0, sup.initial_state())
