"""TabletopEnv: ground-truth plans succeed, drops follow the protocol, scenarios are pure."""

from __future__ import annotations

import math
from typing import Iterator

import pytest

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import Environment
from lera_flow.envs.tabletop import ENTRY, TASKS, TabletopEnv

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
    assert env.name == "tabletop" and ENTRY.traits(env).action_schema == "tabletop"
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


def _drops(env: TabletopEnv, tasks: tuple[int, ...], runs: int) -> list[tuple[dict, object]]:
    """Every drop of the Oracle's ground-truth plans: (what was known before the place, the record)."""
    found = []
    for task_id in tasks:
        for run in range(runs):
            task = env.reset(task_id, run)
            for action in task.plan:
                before = {}
                if action.name == "place" and env.held is not None:
                    before = {"held": env.held, "start": env.position(env.held),
                              "target": env.believed(action.args[0]).position,
                              "others": {n: p for n, p in env.positions().items() if n != env.held}}
                outcome = env.execute(action)
                if outcome.fault == "drop":
                    found.append((before, env.drop_log[-1]))
                    assert env.held is None
                if not outcome.detected:
                    break
    return found


def test_a_drop_is_let_go_half_way_with_the_arm_moving_and_falls_ahead(env: TabletopEnv) -> None:
    # the friction grasp (default): released half-way through the carry with the arm moving,
    # from about 15-20 cm
    drops = _drops(env, (1, 5, 8, 10), 6)
    assert len(drops) >= 8
    ahead = 0
    for before, drop in drops:
        assert drop.block == before["held"]
        sx, sy, _ = before["start"]
        tx, ty, _ = before["target"]
        # half-way through a joint-space motion (a few cm off the straight line): in the middle
        # half of the carry, measured along it
        length2 = (tx - sx) ** 2 + (ty - sy) ** 2
        share = ((drop.released[0] - sx) * (tx - sx) + (drop.released[1] - sy) * (ty - sy)) / length2
        assert 0.25 < share < 0.75, drop
        assert drop.released[2] > 0.14 and drop.landed[2] < drop.released[2] - 0.1, drop
        ahead += math.hypot(drop.landed[0] - drop.released[0], drop.landed[1] - drop.released[1]) < 0.15
    assert ahead >= len(drops) - 1  # it lands near where it was let go (it may tumble on)
    assert sum(1 for before, d in drops if d.landed[2] < 0.025) >= len(drops) // 2  # mostly on the table


def test_an_assisted_drop_falls_under_the_stopped_gripper_half_way() -> None:
    env = TabletopEnv(grasp="assisted")
    try:
        drops = _drops(env, (1, 5, 8, 10), 6)
    finally:
        env.close()
    assert len(drops) >= 8
    for before, drop in drops:
        assert drop.block == before["held"]
        # let go half-way along the carry: the gripper is as far from the start as from the target
        sx, sy, _ = before["start"]
        tx, ty, _ = before["target"]
        mid = ((sx + tx) / 2, (sy + ty) / 2)
        assert math.hypot(drop.released[0] - mid[0], drop.released[1] - mid[1]) < 0.015, drop
        # it fell (it was carried in the air) and landed where physics put it: within a few cm
        # of the release point when nothing stood below, a little further when it hit something
        assert drop.landed[2] < drop.released[2] - 0.03, drop
        offset = math.hypot(drop.landed[0] - drop.gripper[0], drop.landed[1] - drop.gripper[1])
        clear = all(math.hypot(p[0] - drop.released[0], p[1] - drop.released[1]) > 0.1
                    for p in before["others"].values())
        assert offset < (0.03 if clear else 0.10), (drop, clear)
    assert sum(1 for before, d in drops if d.landed[2] < 0.025) >= len(drops) // 2  # mostly on the table


def test_free_spot_drops_stay_available_as_an_option() -> None:
    env = TabletopEnv(drop_landing="free_spot", grasp="assisted")
    try:
        drops = _drops(env, (1, 5, 8), 6)
        assert len(drops) >= 5
        for before, drop in drops:
            x, y, z = drop.landed
            tx, ty, _ = before["target"]
            assert abs(z - TABLE_Z) < 0.003, drop  # on the table ...
            assert math.hypot(x - tx, y - ty) > 0.08, drop  # ... away from the target
    finally:
        env.close()


def test_pick_goes_to_the_believed_pose_and_grasps_nothing_when_it_is_stale() -> None:
    env = TabletopEnv(drop_probability=1.0, drop_places=1)
    try:
        task = env.reset(1, 0)
        for action in task.plan[:3]:
            assert env.execute(action).success
        start = env.believed("cyan block").position
        place = env.execute(task.plan[3])
        assert place.fault == "drop" and not place.success and not place.detected
        assert env.believed("cyan block").position == start  # nobody located it since
        stale = env.execute(Action.of("pick", "cyan block"))
        assert not stale.success and "closed on nothing" in stale.message
        assert stale.detected  # the official checker never reports a pick as failed
        assert env.held is None
        assert env.execute(Action.of("locate", "cyan block")).success
        assert env.believed("cyan block").position == env.position("cyan block")
        fresh = env.execute(Action.of("pick", "cyan block"))
        assert fresh.success and env.held == "cyan block"
    finally:
        env.close()


def test_true_poses_stay_available_as_an_option() -> None:
    env = TabletopEnv(drop_probability=1.0, drop_places=1, poses="true")
    try:
        task = env.reset(1, 0)
        for action in task.plan[:4]:
            env.execute(action)
        assert env.execute(Action.of("pick", "cyan block")).success  # no locate needed
    finally:
        env.close()


def test_place_goes_to_the_targets_believed_pose() -> None:
    # the assisted grasp picks at the believed height, so the stacked yellow block can be taken again
    env = TabletopEnv(drops=False, grasp="assisted")
    try:
        env.reset(7, 0)  # blue on red, yellow on green
        for action in ("locate", "pick"):
            assert env.execute(Action.of(action, "blue block")).success
        assert env.execute(Action.of("locate", "red block")).success
        assert env.execute(Action.of("place", "red block")).success
        # the red block is moved away after it was located ...
        for action in ("locate", "pick"):
            assert env.execute(Action.of(action, "yellow block")).success
        assert env.execute(Action.of("locate", "green block")).success
        assert env.execute(Action.of("place", "green block")).success
        assert env.execute(Action.of("pick", "yellow block")).detected  # stale: grasps nothing
        assert env.held is None
        for action in ("locate", "pick"):
            assert env.execute(Action.of(action, "yellow block")).success
        # ... the green block is where it was located, so a place on it works without a locate
        assert env.execute(Action.of("place", "green block")).success
    finally:
        env.close()


def test_official_detection_and_the_true_outcome_option() -> None:
    official = TabletopEnv(drops=False)
    truthful = TabletopEnv(drops=False, detection="true_outcome")
    try:
        for env in (official, truthful):
            env.reset(1, 0)
            env.execute(Action.of("locate", "red bowl"))
        # a pick at an unlocated-since-moved pose is reported OK only by the official rules
        moves = [Action.of("locate", "cyan block"), Action.of("pick", "cyan block"),
                 Action.of("place", "red bowl"), Action.of("pick", "cyan block")]
        for action in moves:
            a, b = official.execute(action), truthful.execute(action)
            assert a.success == b.success
            assert b.detected == b.success
        assert not a.success and a.detected  # the last pick: cyan moved into the bowl
        # a place is reported by where the block the last pick *named* is: cyan is in the bowl
        empty = official.execute(Action.of("place", "red bowl"))
        assert not empty.success and "holds nothing" in empty.message and empty.detected
        # ... and reported failed when that block is not on the target: gray goes to cyan's
        # stale pose (cyan was located before it moved into the bowl) and lands on the table
        assert official.execute(Action.of("pick", "gray block")).success
        stale = official.execute(Action.of("place", "cyan block"))
        assert not stale.success and not stale.detected
    finally:
        official.close()
        truthful.close()


def test_only_the_first_three_place_calls_can_drop() -> None:
    env = TabletopEnv(drop_probability=1.0)
    try:
        task = TASKS[7]  # four places
        env.reset(8, 0)
        outcomes = [(a, env.execute(a)) for a in task.plan]
        places = [o for a, o in outcomes if a.name == "place"]
        # the fourth is not dropped (whether it lands depends on where the third drop left its target)
        assert [o.fault for o in places] == ["drop", "drop", "drop", ""]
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
    assert not env.execute(Action.of("pick", "pink block")).success  # already holding (reported OK)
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
    assert env.execute(Action.of("pick", "cyan block")).success
    assert env.observe(image=False).text == "gripper: holding the cyan block"
    image = env.observe(image=True).image
    assert image is not None and image.png.startswith(b"\x89PNG")
