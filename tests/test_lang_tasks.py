"""Tasks without an item: `robot 7 { start 402  goal 8810 }`, in task lists and
in arrivals; the item's checks apply only when there is one; `fmt` round trips."""

from __future__ import annotations

import pytest

from lookahead_dsl.diagnostics import DiagnosticError
from lookahead_dsl.semantics import check_text, load_text
from lookahead_dsl.semantics.model import Task, fleet
from lookahead_dsl.syntax import format_text

BIG = "warehouse { grid 100 x 100  storage 212 335 }\n"


def test_a_task_without_an_item():
    model = load_text(BIG + "robot 7 { start 402  goal 8810 }\n")
    (robot,) = model.robots
    assert robot.tasks == (Task(402, None, 8810),)
    assert robot.tasks[0].stops == (("start", 402), ("goal", 8810))


def test_in_task_lists_and_arrivals():
    text = (
        BIG
        + """robot 1 {
  task { start 1  item 212  goal 9000 }
  task { start 9000  goal 2 }
}
at step 5 robot 2 { start 3  goal 9001 }
at step 9 robot 1 { task { goal 40  start 7 } }
mutex cells except waiting delivery
"""
    )
    model = load_text(text)
    tasks = {r.id: r.tasks for r in fleet(model)}
    assert tasks[1] == (Task(1, 212, 9000), Task(9000, None, 2), Task(7, None, 40))
    assert tasks[2] == (Task(3, None, 9001),)


def test_the_item_checks_apply_only_with_an_item():
    _, diagnostics = check_text(
        BIG + "robot 1 { start 1  goal 2 }\nrobot 2 { start 3  item 4  goal 5 }\nmutex cells except waiting delivery\n"
    )
    assert [(d.code, d.message) for d in diagnostics] == [("E302", "robot 2's item 4 is not a storage cell")]


def test_start_and_goal_are_still_checked():
    _, diagnostics = check_text(
        "warehouse { grid 2 x 3  storage 2  blocked 5 }\n"
        "robot 1 { start 2  goal 9 }\nrobot 2 { start 1  goal 5 }\n"
        "robot 3 { start 1  goal 6 }\nmutex cells except waiting delivery\n"
    )
    found = sorted((d.code, d.message) for d in diagnostics if d.severity == "error")
    assert found == [
        ("E301", "goal 9 is outside the grid (cells are 1..6)"),
        ("E303", "robot 3 cannot get from its start 1 to its goal 6"),
        ("E304", "robot 2's goal 5 is blocked"),
    ]


@pytest.mark.parametrize(
    "body, missing",
    [
        ("item 212  goal 50", "start"),
        ("start 1  item 212", "goal"),
        ("item 212", "start and no goal"),
    ],
)
def test_a_task_needs_a_start_and_a_goal(body, missing):
    with pytest.raises(DiagnosticError) as info:
        load_text(BIG + f"robot 1 {{ {body} }}\n")
    (d,) = info.value.diagnostics
    assert (d.code, d.message) == ("E204", f"robot 1's task has no {missing}")


def test_fmt_round_trips_tasks_without_an_item():
    messy = BIG + "robot 7 {start 402   goal 8810}\nat step 3 robot 8 {task{goal 9  start 5}}\n"
    once = format_text(messy)
    assert "robot 7 { start 402  goal 8810 }" in once
    assert "at step 3 robot 8 { task { goal 9  start 5 } }" in once
    assert format_text(once) == once
    assert load_text(once) == load_text(messy)
