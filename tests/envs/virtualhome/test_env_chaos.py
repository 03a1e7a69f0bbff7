"""``VirtualHomeEnv`` behind the Environment protocol, and through the agent loop."""

from __future__ import annotations

import collections

import pytest

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.plan import Action
from lera_flow.action_schemas.render import render_plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.envs import make_env
from lera_flow.envs.base import Environment
from lera_flow.envs.virtualhome import ENTRY
from lera_flow.errors import SimulationError, UsageError


def test_it_is_an_environment_with_one_task_per_episode(vh_env) -> None:
    assert isinstance(vh_env, Environment)
    assert vh_env.name == "virtualhome" and ENTRY.traits(vh_env).action_schema == "virtualhome"
    tasks = vh_env.tasks()
    assert [t.task_id for t in tasks] == [e.episode_id for e in vh_env.dataset.episodes]
    assert collections.Counter(t.family for t in tasks).keys() == {"heat", "fridge", "dishwasher"}
    for task in tasks[:30]:
        assert task.info["seed"] == 100 * task.task_id
        assert task.goals and task.instruction
        episode = vh_env.dataset.episodes[task.task_id - 1]
        obj = episode.changes.add_nodes[0]
        assert f"{obj.class_name} (1001)" in task.objects
        assert any(name.endswith(f"({episode.container_id})") for name in task.objects)
        assert "fridge (289)" in task.objects and "fridge" in task.objects


def test_make_env_builds_it() -> None:
    env = make_env("virtualhome")
    assert env.reset(1, 0).task_id == 1


def test_reset_rejects_other_runs_and_unknown_episodes(vh_env) -> None:
    with pytest.raises(UsageError, match="one run per episode"):
        vh_env.reset(1, 1)
    with pytest.raises(UsageError, match="unknown VirtualHome-ChaOS episode"):
        vh_env.reset(100000, 0)


def test_using_it_before_reset_is_a_simulation_error() -> None:
    env = make_env("virtualhome")
    with pytest.raises(SimulationError, match="reset"):
        env.execute(Action.of("walk", "microwave (297)"))


def test_every_ground_truth_plan_parses_back_with_the_schema(vh_env) -> None:
    schema = load_action_schema("virtualhome")
    for task in vh_env.tasks():
        assert parse_plan(render_plan(task.plan), schema, task.objects) == task.plan
        script = ", ".join(vh_env.dataset.episodes[task.task_id - 1].plan)
        assert parse_plan(script, schema, task.objects) == task.plan


def test_reset_restores_the_initial_state(vh_env) -> None:
    task = vh_env.reset(1, 0)
    for action in task.plan:
        vh_env.execute(action)
    assert all(g.satisfied for g in vh_env.goal_status())
    vh_env.reset(1, 0)
    assert not any(g.satisfied for g in vh_env.goal_status() if "INSIDE" in g.goal)


def test_goal_status_reports_each_condition(vh_env) -> None:
    task = vh_env.reset(1, 0)
    status = vh_env.goal_status()
    assert [g.goal for g in status] == list(task.goals)
    assert [g.goal for g in status] == [
        "food_bacon (1001) INSIDE microwave (297)",
        "microwave (297) is CLOSED",
        "microwave (297) is ON",
    ]
    assert [g.satisfied for g in status] == [False, True, False]


def test_observe_gives_text_and_an_image_only_when_asked(vh_env) -> None:
    vh_env.reset(1, 0)
    plain = vh_env.observe(image=False)
    assert plain.image is None and "microwave (297)" in plain.text
    with_image = vh_env.observe(image=True)
    assert with_image.text == plain.text
    assert with_image.image is not None and with_image.image.label == "schematic, not a camera image"


def _episode(runtime, task: int, pipeline: str):  # type: ignore[no-untyped-def]
    return runtime.run((pipeline, "reference", task, 0))


def _runtime(vh_env):  # type: ignore[no-untyped-def]
    from tests.agent.runs import runtime

    return runtime("virtualhome", environment=vh_env, pipelines=["none", "lera"])


def _subset() -> list[int]:
    from lera_flow.envs.virtualhome.chaos_dataset import load_dataset

    seen: collections.Counter = collections.Counter()
    ids = []
    for e in load_dataset().episodes:
        key = (e.task_type, e.change_kind)
        if seen[key] < 4:
            seen[key] += 1
            ids.append(e.episode_id)
    return ids


def test_oracle_through_the_agent_succeeds_exactly_on_unchanged_episodes(vh_env) -> None:
    runtime = _runtime(vh_env)
    for task_id in _subset():
        record = _episode(runtime, task_id, "none")
        variant = vh_env.tasks()[task_id - 1].info["variant"]
        assert record.success == (variant == "original"), task_id
        assert not record.replans


@pytest.mark.slow
def test_lera_with_the_reference_model_solves_the_subset(vh_env) -> None:
    runtime = _runtime(vh_env)
    ids = _subset()
    records = [_episode(runtime, task_id, "lera") for task_id in ids]
    solved = sum(r.success for r in records)
    assert solved / len(records) >= 0.99, [(r.task, r.end_reason, r.failure_message) for r in records if not r.success]
    changed = [r for r in records if r.replans]
    assert changed and all(r.success for r in changed)

