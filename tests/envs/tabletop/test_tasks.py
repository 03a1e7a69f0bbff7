"""The task table: ten tasks whose plans, goals and objects agree with each other."""

from __future__ import annotations

import pytest

from lera_flow.envs.tabletop import TASK_TABLE, TASKS, describe_tasks


def test_ten_tasks_numbered_one_to_ten() -> None:
    assert [t.task_id for t in TASKS] == list(range(1, 11))
    assert all(t.family == str(t.task_id) for t in TASKS)


@pytest.mark.parametrize("spec", TASK_TABLE, ids=lambda s: f"task{s.task_id}")
def test_plan_is_locate_pick_locate_place_per_move_then_done(spec) -> None:
    task = TASKS[spec.task_id - 1]
    names = [a.name for a in task.plan]
    assert names == ["locate", "pick", "locate", "place"] * len(spec.moves) + ["done"]
    for i, (obj, target) in enumerate(spec.moves):
        chunk = task.plan.actions[4 * i : 4 * i + 4]
        assert [a.args for a in chunk] == [(obj,), (obj,), (target,), (target,)]
    mentioned = {arg for a in task.plan for arg in a.args} | {g.obj for g in spec.goals} | {g.support for g in spec.goals}
    assert mentioned <= set(task.objects)
    assert task.goals == tuple(f"{g.obj} on {g.support}" for g in spec.goals)


def test_paper_plan_lengths() -> None:
    # The paper: "Place red block in red bowl" needs 4 actions, the two towers in bowls 16.
    assert len(TASKS[0].plan) - 1 == 4
    assert len(TASKS[7].plan) - 1 == 16


def test_describe_tasks_lists_every_task() -> None:
    text = describe_tasks()
    for task in TASKS:
        assert task.instruction in text


def test_official_texts_add_no_mapping_and_clear_texts_keep_theirs() -> None:
    from lera_flow.envs.tabletop.tasks import CLEAR_TASKS, tasks_worded

    assert tasks_worded("official") == TASKS and tasks_worded("clear") == CLEAR_TASKS
    for task_id in (5, 6, 10):
        official, clear = TASKS[task_id - 1].instruction, CLEAR_TASKS[task_id - 1].instruction
        assert "(" in clear and "(" not in official  # the clear texts spell out a mapping or an order
        assert " to " not in official and "then yellow" not in official
    assert "blue, yellow and red" in TASKS[8].instruction  # the official goal names the three blocks
    assert [t.plan for t in CLEAR_TASKS] == [t.plan for t in TASKS]


def test_describe_tasks_follows_the_task_text_option() -> None:
    from lera_flow.envs.tabletop import TabletopOptions
    from lera_flow.envs.tabletop.tasks import CLEAR_TASKS

    text = describe_tasks(TabletopOptions(task_text="clear"))
    assert CLEAR_TASKS[4].instruction in text and TASKS[4].instruction not in text
