"""Safety over random warehouses: no two robots ever share a grid cell, and
every run ends delivered or blocked with a reason (hypothesis, 1,200 cases,
of which at least 1,000 distinct warehouses with their tasks).

The warehouse is drawn from a Random that hypothesis controls, not from a drawn
seed: inside a composite, hypothesis repeats small integers so often that 1,000
examples held only about 150 distinct seeds (430 distinct warehouses)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from lookahead_dsl.online import OnlineSupervisor, run_supervisor
from tests.online_instances import first_model


@st.composite
def instances(draw):
    robots = draw(st.sampled_from([2, 3, 4]))
    n = draw(st.sampled_from([1, 2, 3, 4] if robots < 4 else [1, 2]))
    rows, cols = draw(st.integers(5, 6)), draw(st.integers(4, 7))
    return dict(
        model=first_model(draw(st.randoms(use_true_random=False)), robots, rows, cols),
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


@settings(max_examples=1200, deadline=None)
@given(instances())
def test_runs_are_safe_and_end_with_an_answer(case):
    model, rms = case.pop("model")
    sup = OnlineSupervisor(model, rms, **case)
    run = run_supervisor(sup)
    _check_run(run, sup)
    if case["guard"] == "rescue":
        assert run.outcome == "delivered"


def test_the_instances_are_1000_distinct_warehouses():
    """Small grids repeat: 1,200 examples hold about 1,080 to 1,100 distinct ones."""
    seen: list[tuple] = []

    @settings(max_examples=1200, deadline=None, database=None)
    @given(instances())
    def collect(case):
        model = case["model"][0]
        seen.append((model.warehouse, model.robots))

    collect()
    assert len(seen) == 1200 and len(set(seen)) >= 1000, len(set(seen))
