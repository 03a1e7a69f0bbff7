"""TabletopEnv: ground-truth plans succeed, drops follow the protocol, scenarios are pure."""

from __future__ import annotations

import math
from typing import Iterator

import pytest

from lera_flow.envs.base import Environment
from lera_flow.envs.tabletop import TASKS, TabletopEnv
from lera_flow.schemas.plan import Action, Plan

TABLE_Z = 0.02  # a cube's centre when it lies on the table


@pytest.fixture(scope="module")
def env() -> Iterator[TabletopEnv]:
    e = TabletopEnv()
    yield e
    e.close()


@pytest.fixture(scope="module")
def calm_env() -> Iterator[TabletopEnv]:
    e = TabletopEnv(drops=False)
    yield e
    e.close()


def run_plan(env: TabletopEnv, plan: Plan) -> list:
    """Execute every action (the Oracle: a failed action is skipped)."""
    return [(a, env.execute(a)) for a in plan]


def test_implements_the_environment_protocol(env: TabletopEnv) -> None:
    assert isinstance(env, Environment)
    assert env.name == "tabletop" and env.action_schema == "tabletop"
    assert [t.task_id for t in env.tasks()] == list(range(1, 11))


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS, ids=lambda t: f"task{t.task_id}")
def test_ground_truth_plan_succeeds_without_drops(calm_env: TabletopEnv, task) -> None:
    for run in range(10):
        calm_env.reset(task.task_id, run)
        steps = run_plan(calm_env, task.plan)
        failed = [(str(a), o.message) for a, o in steps if not o.success]
        assert not failed, (run, failed)
        assert all(s.satisfied for s in calm_env.goal_status())
        assert calm_env.held is None


def test_dropped_block_lies_on_the_table_away_from_the_target(env: TabletopEnv) -> None:
    drops = 0
    for task in (TASKS[0], TASKS[4], TASKS[7]):
        for run in range(6):
            env.reset(task.task_id, run)
            for action in task.plan:
                held = env.held
                outcome = env.execute(action)
                if action.name == "place" and not outcome.success and "dropped" in outcome.message:
                    drops += 1
                    target = action.args[0]
                    x, y, z = env.position(held)
                    tx, ty, _ = env.position(target)
                    assert abs(z - TABLE_Z) < 0.003, (task.task_id, run, z)
                    assert math.hypot(x - tx, y - ty) > 0.08, (task.task_id, run)
                    assert env.held is None
                    assert "lies on the table" in outcome.message
                    assert not any(s.goal.startswith(held) and s.satisfied for s in env.goal_status())
    assert drops >= 5


def test_only_the_first_three_place_calls_can_drop() -> None:
    env = TabletopEnv(drop_probability=1.0)
    try:
        task = TASKS[7]  # four places
        env.reset(8, 0)
        outcomes = [(a, env.execute(a)) for a in task.plan]
        places = [o for a, o in outcomes if a.name == "place"]
        assert [o.success for o in places] == [False, False, False, True]
        assert env.place_calls == 4 and env.drop_count == 3
    finally:
        env.close()


def test_place_calls_that_fail_for_other_reasons_still_count() -> None:
    env = TabletopEnv(drop_probability=1.0)
    try:
        task = env.reset(1, 0)
        for _ in range(3):
            assert not env.execute(Action.of("place", "red bowl")).success  # holding nothing
        assert env.place_calls == 3 and env.drop_count == 0
        outcomes = run_plan(env, task.plan)
        assert all(o.success for _, o in outcomes)  # the 4th place call cannot drop
    finally:
        env.close()


def _trace(env: TabletopEnv, task_id: int, run: int) -> tuple:
    task = env.reset(task_id, run)
    start = env.positions()
    outcomes = tuple((str(a), o.success, o.message) for a, o in run_plan(env, task.plan))
    return start, outcomes, env.positions(), env.goal_status()


def test_same_scenario_is_identical_and_run_order_does_not_matter(env: TabletopEnv) -> None:
    a1 = _trace(env, 3, 4)
    b = _trace(env, 8, 1)
    a2 = _trace(env, 3, 4)
    assert a1 == a2  # exact: poses are compared as floats
    fresh = TabletopEnv()
    try:
        assert _trace(fresh, 3, 4) == a1
        assert _trace(fresh, 8, 1) == b
    finally:
        fresh.close()


def test_different_runs_have_different_start_poses(env: TabletopEnv) -> None:
    env.reset(2, 0)
    first = env.positions()
    env.reset(2, 1)
    assert env.positions() != first


def test_rendering_does_not_change_the_outcome() -> None:
    plain, noisy = TabletopEnv(), TabletopEnv(render_noise=0.05)
    try:
        task = plain.reset(5, 3)
        noisy.reset(5, 3)
        for action in task.plan:
            noisy.observe(image=True)
            assert plain.execute(action) == noisy.execute(action)
        assert plain.positions() == noisy.positions()
    finally:
        plain.close()
        noisy.close()


def test_impossible_actions_fail_without_raising(env: TabletopEnv) -> None:
    env.reset(1, 0)
    cases = [
        Action.of("locate", "purple block"),
        Action.of("pick", "purple block"),
        Action.of("place", "red bowl"),  # holding nothing
        Action.of("pick", "red bowl"),  # bowls are not picked
        Action.of("fly", "red bowl"),
        Action.of("pick"),
        Action.of("done"),  # goal not reached
    ]
    for action in cases:
        outcome = env.execute(action)
        assert not outcome.success and outcome.message, action
    assert env.execute(Action.of("pick", "gray block")).success
    assert not env.execute(Action.of("pick", "pink block")).success  # already holding
    assert not env.execute(Action.of("place", "gray block")).success  # on itself


def test_locate_reports_the_true_pose(env: TabletopEnv) -> None:
    env.reset(7, 2)
    outcome = env.execute(Action.of("locate", "green block"))
    x, y, z = env.position("green block")
    assert outcome.success and f"({x:.3f}, {y:.3f}, {z:.3f})" in outcome.message


def test_observation_text_is_minimal_and_image_only_on_request(env: TabletopEnv) -> None:
    env.reset(1, 0)
    assert env.observe(image=False).image is None
    assert env.observe(image=False).text == "gripper: empty"
    env.execute(Action.of("pick", "cyan block"))
    assert env.observe(image=False).text == "gripper: holding the cyan block"
    image = env.observe(image=True).image
    assert image is not None and image.png.startswith(b"\x89PNG")
