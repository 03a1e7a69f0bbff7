"""The friction grasp (the default, as the official code grasps): fingers that squeeze, nothing attached.

The xArm's finger links collide with the blocks and close with a bounded force
at one fixed gripper yaw; a block is held only by contact friction, so it may
sit tilted between the fingers, slip while lifting, or not be held at all when
it lies on an edge or across the jaws. Which block the lift took along is read
back from the poses. Deciding what an action means is ``env``; moving the arm
is ``robot``; the rigid, straightened grasp (``--env-opt grasp=assisted``) is
``robot.Arm.attach`` and ``grasp``.
"""

from __future__ import annotations

import math
from typing import Mapping

from lera_flow.envs.tabletop.bullet import pb
from lera_flow.envs.tabletop.robot import DRIVE_JOINT, GRIPPER_OPEN, Arm
from lera_flow.envs.tabletop.scene import BLOCK_HALF, TABLE_TOP, kind_of

Position = tuple[float, float, float]

FIXED_YAW = 0.0
"""The gripper never turns to a block: its jaws always close along the world y axis."""
HOVER_HEIGHT = 0.20
"""Grasp-point height above a block before and after a pick (the official hover)."""
CARRY_HEIGHT = 0.15
"""Grasp-point height over a place target (the official carry height); a carry starts at
``HOVER_HEIGHT`` after a pick, so a drop half-way falls from about 17 cm."""
PICK_HEIGHT = TABLE_TOP + BLOCK_HALF
"""A pick always closes at table height, as the official pick does (z = 2.5 cm for its tip)."""
FULLY_CLOSED = 0.85
"""Finger angle the motors drive to; a block between the jaws stops them earlier."""
SQUEEZE_FORCE = 20.0
"""Newton-metres per finger joint: enough to lift a 50 g cube by friction, not to crush through it."""
FINGER_LINKS = (9, 12)
"""The two finger pads: the only gripper links that touch blocks."""
FINGER_FRICTION = (10.0, 1.0, 1.0)
"""Lateral, spinning and rolling friction of the pads (the official Robotiq fingers' values)."""
CLOSE_STEPS = 180
"""0.75 s at 1/240 s for the jaws to close at 1 rad/s (the official pick waits 240 steps of 1/480 s)."""
OPEN_STEPS = 60
MAX_OPEN_STEPS = 240
OPEN_ENOUGH = 0.05
"""Drive-joint angle (rad) below which the jaws count as open."""
HOLD_DISTANCE = 0.04
"""A block whose centre is this close to the grasp point after a lift is held."""
DROP_CARRY_SPEED = 0.3
"""Average m/s of a carry that drops its block half-way: the block leaves the fingers at the
profile's mid-point speed (about 0.45 m/s), as the official slowing arm releases it moving."""


def enable(arm: Arm, blocks: Mapping[str, int]) -> None:
    """Let the finger pads touch the blocks, with the official pads' friction, and couple the
    finger joints to one motor as the gripper's linkage does (the gripper base still touches nothing)."""
    lateral, spinning, rolling = FINGER_FRICTION
    arm.follow_drive = True
    for link in FINGER_LINKS:
        pb.changeDynamics(arm.robot, link, lateralFriction=lateral, spinningFriction=spinning,
                          rollingFriction=rolling, frictionAnchor=True, physicsClientId=arm.client)
        for body in blocks.values():
            pb.setCollisionFilterPair(arm.robot, body, link, -1, 1, physicsClientId=arm.client)


def squeeze(arm: Arm) -> None:
    """Close the jaws with a bounded force and wait until they stop (on a block or fully closed)."""
    arm._drive_gripper(FULLY_CLOSED, force=SQUEEZE_FORCE)
    arm.step(CLOSE_STEPS)


def open_wide(arm: Arm) -> None:
    """Open the jaws and wait until they are open (before going down to a block)."""
    arm._drive_gripper(GRIPPER_OPEN)
    for _ in range(0, MAX_OPEN_STEPS, 4):
        if pb.getJointState(arm.robot, DRIVE_JOINT, physicsClientId=arm.client)[0] < OPEN_ENOUGH:
            return
        arm.step(4)


def let_go(arm: Arm, steps: int = OPEN_STEPS) -> None:
    """Open the jaws (the block, if any, is no longer held)."""
    arm.held = None
    arm.set_gripper(GRIPPER_OPEN, steps=steps)


def held_block(grasp_point: Position, positions: Mapping[str, Position]) -> str | None:
    """The block that rose with the gripper: the nearest block centre within ``HOLD_DISTANCE``
    of the grasp point and clear of the table, or None."""
    near = [
        (math.dist(p, grasp_point), name)
        for name, p in positions.items()
        if kind_of(name) == "block" and p[2] > TABLE_TOP + 2 * BLOCK_HALF and math.dist(p, grasp_point) < HOLD_DISTANCE
    ]
    return min(near)[1] if near else None
