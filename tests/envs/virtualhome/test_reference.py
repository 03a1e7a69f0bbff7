"""The reference planner: from the true state, a plan that repairs every change kind."""

from __future__ import annotations

import collections

import pytest

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.envs.virtualhome.chaos_dataset import load_dataset


def _sample() -> list[int]:
    """Up to 3 changed episodes per (task type, change kind, closed container)."""
    seen: collections.Counter = collections.Counter()
    ids = []
    for e in load_dataset().episodes:
        key = (e.task_type, e.change_kind, e.closed_container_id)
        if e.variant == "changed" and seen[key] < 3:
            seen[key] += 1
            ids.append(e.episode_id)
    return ids


@pytest.fixture(scope="module")
def schema():
    return load_action_schema("virtualhome")


def _run_until_failure(env, task):
    for index, action in enumerate(task.plan):
        if not env.execute(action).success:
            return index
    return None


@pytest.mark.parametrize("episode_id", _sample())
def test_a_repaired_plan_succeeds_for_every_change_kind(vh_env, schema, episode_id) -> None:
    task = vh_env.reset(episode_id, 0)
    failed_at = _run_until_failure(vh_env, task)
    assert failed_at == task.info["expected_failure_step"]
    remaining = type(task.plan)(actions=task.plan.actions[failed_at:])
    hints = vh_env.reference_hints(task.plan[failed_at], remaining)
    assert hints.failure and hints.facts
    plan = parse_plan("[" + ", ".join(hints.plan) + "]", schema, task.objects)
    for action in plan:
        out = vh_env.execute(action)
        assert out.success, (episode_id, str(action), out.message)
    assert all(g.satisfied for g in vh_env.goal_status()), episode_id


def test_the_repair_matches_the_change(vh_env) -> None:
    expected_second = {"appliance_on": "switchoff", "unplugged": "plugin", "inside_closed_container": "open"}
    for episode_id in _sample():
        task = vh_env.reset(episode_id, 0)
        failed_at = _run_until_failure(vh_env, task)
        hints = vh_env.reference_hints(task.plan[failed_at], task.plan)
        kind = task.info["change_kind"]
        assert hints.plan[0].startswith("walk("), hints.plan
        assert hints.plan[1].startswith(expected_second[kind]), (kind, hints.plan)
        if kind == "unplugged":
            assert any(step.startswith("plugin(") for step in hints.plan)
        if kind == "appliance_on":
            assert not any(step.startswith("plugin(") for step in hints.plan)
        if kind == "inside_closed_container":
            closed = vh_env.episode.closed_container_id
            assert hints.plan[:2] == (
                f"walk('{vh_env._view().node(closed).name}')",
                f"open('{vh_env._view().node(closed).name}')",
            )


def test_the_reference_plan_at_the_start_of_an_original_episode_is_the_ground_truth(vh_env) -> None:
    from lera_flow.action_schemas.render import render_action

    for episode in load_dataset().episodes[:12]:
        if episode.variant != "original":
            continue
        task = vh_env.reset(episode.episode_id, 0)
        hints = vh_env.reference_hints(None, task.plan)
        assert hints.plan == tuple(render_action(a) for a in task.plan)


def test_an_already_open_container_is_not_opened_again(vh_env, schema) -> None:
    from lera_flow.action_schemas.plan import Action

    task = vh_env.reset(1, 0)
    for action in task.plan[:4]:  # walk, grab, walk, open
        assert vh_env.execute(action).success
    hints = vh_env.reference_hints(task.plan[3], task.plan)
    assert not any(step.startswith("open(") for step in hints.plan)
    assert hints.plan[1].startswith("putin(")
    assert vh_env.execute(Action.of("close", "microwave (297)")).success
    assert vh_env.execute(Action.of("switchon", "microwave (297)")).success
    hints = vh_env.reference_hints(None, task.plan)
    assert hints.plan[1:4] == ("switchoff('microwave (297)')", "open('microwave (297)')",
                               "putin('food_bacon (1001)', 'microwave (297)')")


# -- repair_plan: the reference for tasks on their own graph ------------------------------

EXAMPLE = __import__("pathlib").Path(__file__).resolve().parents[3] / "docs" / "examples" / "virtualhome_tasks.yaml"


def _changed_env(task_id: int, **changes):  # type: ignore[no-untyped-def]
    from lera_flow.envs.virtualhome.chaos_dataset import GraphChanges
    from lera_flow.envs.virtualhome.env_graph_tasks import GraphTasksEnv
    from lera_flow.envs.virtualhome.options import VirtualHomeOptions

    env = GraphTasksEnv(VirtualHomeOptions(dataset=str(EXAMPLE)))
    env.put_task(env.spec(task_id).model_copy(update={"task_id": 9, "changes": GraphChanges(**changes)}))
    return env


def _repair_after_first_failure(env):  # type: ignore[no-untyped-def]
    from lera_flow.action_schemas.plan import Plan

    task = env.reset(9, 0)
    index = _run_until_failure(env, task)
    assert index is not None
    hints = env.reference_hints(task.plan[index], Plan(actions=task.plan.actions[index:]))
    plan = parse_plan("\n".join(hints.plan), load_action_schema("virtualhome"), task.vocabulary)
    for action in plan:
        assert env.execute(action).success, action
    return list(hints.plan), all(g.satisfied for g in env.goal_status())


@pytest.mark.parametrize(
    "task_id,changes,first",
    [
        (1, {"set_states": ({"node": 2, "states": ["SITTING"]},)}, ["standup()", "walk('food_apple (12)')"]),
        (1, {"remove_edges": ((12, "ON", 11), (12, "CLOSE", 11), (11, "CLOSE", 12)),
             "add_edges": ((12, "INSIDE", 13), (12, "CLOSE", 13), (13, "CLOSE", 12))},
         ["walk('microwave (13)')", "open('microwave (13)')", "grab('food_apple (12)')"]),
        (1, {"set_states": ({"node": 10, "states": ["OPEN", "PLUGGED_IN"]},)},
         ["putin('food_apple (12)', 'fridge (10)')"]),
        (2, {"set_states": ({"node": 13, "states": ["CLOSED", "OFF", "PLUGGED_OUT"]},)},
         ["plugin('microwave (13)')", "switchon('microwave (13)')"]),
    ],
    ids=["stand up first", "open what it is shut in", "skip an open that is done", "plug in"],
)
def test_repair_plan_inserts_what_the_true_state_lacks(task_id: int, changes: dict, first: list[str]) -> None:
    plan, reached = _repair_after_first_failure(_changed_env(task_id, **changes))
    assert plan[: len(first)] == first
    assert reached


def test_repair_plan_leaves_what_it_cannot_fix() -> None:
    from lera_flow.action_schemas.plan import Action
    from lera_flow.envs.virtualhome.executor import CheckedExecutor
    from lera_flow.envs.virtualhome.reference import repair_plan

    env = _changed_env(1)
    env.reset(9, 0)
    impossible = [Action.of("greet", "kitchentable (11)")]  # a table is never a person
    assert repair_plan(env._state, 2, impossible, CheckedExecutor()) == impossible
