"""Goal conditions in eai-eval's vh_goal form: the three forms, duplicates, how they are checked."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from lera_flow.envs.virtualhome.goals import TaskGoal, goals_from_vh_goal


def test_the_three_forms_read_as_eai_eval_writes_them() -> None:
    state = TaskGoal.model_validate({"id": 417, "class_name": "computer", "state": "ON"})
    edge = TaskGoal.model_validate({"from_id": 65, "relation_type": "HOLDS_RH", "to_id": 1000})
    action = TaskGoal(action="LOOKAT|WATCH")
    names = {417: "computer (417)", 65: "character (65)", 1000: "mug (1000)"}.__getitem__
    assert state.describe(names) == "computer (417) is ON"
    assert edge.describe(names) == "character (65) HOLDS_RH mug (1000)"
    assert action.describe(names) == "executed LOOKAT or WATCH"
    assert state.node_ids() == (417,) and edge.node_ids() == (65, 1000) and action.node_ids() == ()


@pytest.mark.parametrize(
    "data", [{}, {"id": 1}, {"id": 1, "state": "ON", "action": "GRAB"}, {"from_id": 1, "to_id": 2}, {"colour": "red"}]
)
def test_anything_else_is_rejected(data: dict) -> None:
    with pytest.raises(ValidationError):
        TaskGoal.model_validate(data)


def test_duplicates_in_a_definition_count_once() -> None:
    goals = goals_from_vh_goal(
        [{"from_id": 65, "relation_type": "FACING", "to_id": 1000}] * 2 + [{"id": 1000, "state": "ON"}],
        ["LOOKAT|WATCH", "LOOKAT|WATCH"],
    )
    assert len(goals) == 3


def test_a_required_action_is_met_once_one_of_them_succeeded() -> None:
    goal = TaskGoal(action="LOOKAT|WATCH")
    assert not goal.holds(None, ["walk", "turnto"])  # type: ignore[arg-type]
    assert goal.holds(None, ["walk", "watch"])  # type: ignore[arg-type]
