"""``GraphTasksEnv`` on a small task file: vocabulary, goals, observations and reference hints."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.action_schemas.plan import Action
from lera_flow.envs.base import Environment
from lera_flow.envs.virtualhome.chaos_dataset import GraphChanges, StateChange
from lera_flow.envs.virtualhome.env_graph_tasks import GraphTasksEnv
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.errors import SimulationError, UsageError

EXAMPLE = Path(__file__).resolve().parents[3] / "docs" / "examples" / "virtualhome_tasks.yaml"


@pytest.fixture()
def env() -> GraphTasksEnv:
    return GraphTasksEnv(VirtualHomeOptions(dataset=str(EXAMPLE)))


def test_it_is_an_environment_with_one_run_per_task(env: GraphTasksEnv) -> None:
    assert isinstance(env, Environment)
    with pytest.raises(UsageError, match="one run per episode"):
        env.reset(1, 1)
    with pytest.raises(UsageError, match="unknown .* episode 9"):
        env.reset(9, 0)
    with pytest.raises(SimulationError, match="reset"):
        env.execute(Action.of("walk", "kitchen (1)"))


def test_the_vocabulary_holds_every_node_and_short_names(env: GraphTasksEnv) -> None:
    task = env.tasks()[0]
    assert {"kitchen (1)", "character (2)", "fridge (10)", "kitchentable (11)", "food_apple (12)", "microwave (13)"} <= set(task.objects)
    assert task.vocabulary["food_apple"] == ["food_apple (12)"]


def test_goals_follow_the_state_and_required_actions_the_steps(env: GraphTasksEnv) -> None:
    task = env.reset(2, 0)
    assert [g.satisfied for g in env.goal_status()] == [False, False, False]
    for action in task.plan[:-1]:
        assert env.execute(action).success
    assert [g.satisfied for g in env.goal_status()] == [True, False, False]
    assert env.execute(task.plan[-1]).success
    assert all(g.satisfied for g in env.goal_status())
    env.reset(2, 0)
    assert not any(g.satisfied for g in env.goal_status())  # reset starts over, the step record too


def test_the_observation_names_the_task_objects_and_the_agent(env: GraphTasksEnv) -> None:
    task = env.reset(2, 0)
    for action in task.plan[:2]:
        env.execute(action)
    text = env.observe(image=False).text
    assert "holding food_apple (12)" in text
    assert "- microwave (13): " in text and "closed, switched off, plugged in" in text
    picture = env.observe(image=True).image
    assert picture is not None and picture.label == "schematic, not a camera image"


def test_reference_hints_repair_a_changed_start(env: GraphTasksEnv) -> None:
    spec = env.spec(2)
    env.put_task(spec.model_copy(update={"task_id": 3, "changes": GraphChanges(
        set_states=(StateChange(node=13, states=("CLOSED", "ON", "PLUGGED_IN")),))}))
    task = env.reset(3, 0)
    outcomes = [env.execute(a) for a in task.plan[:4]]
    assert not outcomes[3].success and "still on" in outcomes[3].message
    hints = env.reference_hints(task.plan[3], type(task.plan)(actions=task.plan.actions[3:]))
    assert hints.plan[0] == "switchoff('microwave (13)')" and hints.plan[1] == "open('microwave (13)')"
    assert "open('microwave (13)') failed" in hints.failure
    assert any("microwave (13)" in f and "switched on" in f for f in hints.facts)
