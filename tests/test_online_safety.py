"""Safety over random warehouses: no two robots ever share a grid cell, and
every run ends delivered or blocked with a reason (hypothesis, 1,000 cases)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from tests.online_instances import some_model


@st.composite
def instances(draw):
    robots = draw(st.integers(2, 4))
    n = draw(st.integers(1, 4 if robots < 4 else 2))
    return dict(
        seed=draw(st.integers(0, 10**6)), robots=robots,
        rows=draw(st.integers(5, 6)), cols=draw(st.integers(4, 7)),
        lookahead=n,
        attitude=draw(st.sampled_from(["optimistic", "conservative"])),
        reading=draw(st.sampled_from(["window", "horizon"])),
        choice=draw(st.sampled_from(["smallest", "largest", "random", "progress"])),
        decompose=draw(st.booleans()),
        guard=draw(st.sampled_from(["off", "off", "filter", "rescue"])),
    )


def _check_run(run, sup):
    exempt = sup.mutex.exempt
    for step in run.steps:
        grid = [c for c in step.state if c not in exempt]
        assert len(grid) == len(set(grid)), f"collision at {step.state}"
    final = [c for c in run.final_state if c not in exempt]
    assert len(final) == len(set(final))
    assert run.outcome in ("delivered", "blocked")
    if run.outcome == "delivered":
        assert all(c == sup.model.warehouse.delivery_cell for c in run.final_state)
    else:
        assert run.reason and run.robots_involved
        assert run.steps[-1].enabled == () and run.steps[-1].fired is None


@settings(max_examples=1000, deadline=None)
@given(instances())
def test_runs_are_safe_and_end_with_an_answer(case):
    model, rms = some_model(case.pop("seed"), case.pop("robots"), case.pop("rows"), case.pop("cols"))
    sup = OnlineSupervisor(model, rms, **case)
    run = run_supervisor(sup)
    _check_run(run, sup)
    if case["guard"] == "rescue":
        assert run.outcome == "delivered"
