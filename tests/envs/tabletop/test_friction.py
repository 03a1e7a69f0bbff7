"""The friction grasp: nothing attached, the fingers hold the block; the pick probe leaves no trace."""

from __future__ import annotations

import math
from typing import Iterator

import pytest

from lera_flow.action_schemas.plan import Action
from lera_flow.envs.tabletop import TabletopEnv
from lera_flow.envs.tabletop import friction
from lera_flow.envs.tabletop.bullet import pb


@pytest.fixture(scope="module")
def env() -> Iterator[TabletopEnv]:
    e = TabletopEnv(drops=False)
    yield e
    e.close()


def test_a_picked_block_is_held_by_the_fingers_alone(env: TabletopEnv) -> None:
    env.reset(1, 0)
    assert env.execute(Action.of("pick", "cyan block")).success
    arm = env._world.arm  # type: ignore[union-attr]
    assert arm is not None and arm.constraint is None  # no rigid attachment
    assert pb.getNumConstraints(physicsClientId=arm.client) == 0
    assert math.dist(env.position("cyan block"), arm.grasp_point()) < friction.HOLD_DISTANCE
    assert env.position("cyan block")[2] > 0.15  # lifted to the hover height


def test_opening_the_fingers_lets_the_block_fall(env: TabletopEnv) -> None:
    env.reset(1, 1)
    assert env.execute(Action.of("pick", "cyan block")).success
    friction.let_go(env._world.arm)  # type: ignore[union-attr]
    env._world.settle()  # type: ignore[union-attr]
    assert env.position("cyan block")[2] < 0.03


def _gripper_heading(env: TabletopEnv) -> float:
    """Degrees: where the gripper base link's x axis points in the table plane."""
    arm = env._world.arm  # type: ignore[union-attr]
    assert arm is not None
    orn = pb.getLinkState(arm.robot, 7, computeForwardKinematics=1, physicsClientId=arm.client)[5]
    m = pb.getMatrixFromQuaternion(orn)
    return math.degrees(math.atan2(m[3], m[0]))


def _pick_turned(env: TabletopEnv, degrees: float) -> float:
    env.reset(1, 2)
    scene = env._world.scene  # type: ignore[union-attr]
    assert scene is not None
    quat = pb.getQuaternionFromEuler((0, 0, math.radians(degrees)))
    pb.resetBasePositionAndOrientation(scene.bodies["cyan block"], env.position("cyan block"), quat,
                                       physicsClientId=scene.client)
    env.execute(Action.of("locate", "cyan block"))
    env.execute(Action.of("pick", "cyan block"))
    return _gripper_heading(env)


def test_the_jaws_keep_their_yaw_whatever_the_blocks(env: TabletopEnv) -> None:
    # the official gripper never turns to a block; the assisted grasp turns to its located yaw
    assert _pick_turned(env, 30.0) == pytest.approx(_pick_turned(env, 0.0), abs=2.0)
    assisted = TabletopEnv(drops=False, grasp="assisted")
    try:
        turn = _pick_turned(assisted, 30.0) - _pick_turned(assisted, 0.0)
        assert abs((turn + 180) % 360 - 180) == pytest.approx(30.0, abs=3.0)
    finally:
        assisted.close()


def test_the_pick_probe_leaves_the_scene_as_it_was(env: TabletopEnv) -> None:
    env.reset(2, 0)
    before, steps = env.positions(), env.physics_steps
    assert env.pick_problem("blue block") == ""
    assert env.positions() == before and env.physics_steps == steps and env.held is None
    assert env.execute(Action.of("pick", "blue block")).success  # the real pick still works


def test_the_assisted_grasp_stays_an_option() -> None:
    assisted = TabletopEnv(drops=False, grasp="assisted")
    try:
        assisted.reset(1, 0)
        assert assisted.execute(Action.of("pick", "cyan block")).success
        assert assisted._world is not None and assisted._world.arm.constraint is not None
    finally:
        assisted.close()
