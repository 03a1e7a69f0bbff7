"""What ``locate``, ``pick`` and ``place`` do in a tabletop ``World``: the arm's motions and their true outcome.

Pick and place go to the pose last located (or the true one, ``poses=true``);
each returns the ``StepOutcome`` that really happened. Whether a place drops
its block is ``drops``; what the official detector reports is ``detection``.
"""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict

from lera_flow.envs.base import StepOutcome
from lera_flow.envs.tabletop import grasp
from lera_flow.envs.tabletop.bullet import pb
from lera_flow.envs.tabletop.robot import GRIPPER_CLOSED, GRIPPER_OPEN, HOME_GRASP_POINT
from lera_flow.envs.tabletop.scene import BLOCK_HALF, TABLE_TOP, kind_of
from lera_flow.envs.tabletop.world import Position, World

MIN_CARRY_HEIGHT = 0.10
"""Lowest grasp-point height for travel (keeps the gripper in the camera frame)."""
CARRY_CLEARANCE = 0.05
"""Travel height above the highest block top: a held cube clears every stack by 3 cm."""
RELEASE_GAP = 0.006
"""A placed object is let go this far above its support."""
REACH = (0.18, 0.66)
"""Horizontal distance from the robot base the gripper can work at (metres)."""


class Carry(BaseModel):
    """A place that can go ahead: the held block, the target, where the gripper travels to
    (``over`` the target at carry height) and the grasp-point height at which it lets go."""

    model_config = ConfigDict(frozen=True)

    held: str
    target: str
    over: Position
    release: float


def fail(message: str, fault: str = "") -> StepOutcome:
    return StepOutcome(success=False, message=message, fault=fault)


def locate(world: World, name: str) -> StepOutcome:
    world.believed[name] = pose = world.true_pose(name)
    x, y, z = pose.position
    return StepOutcome(success=True, message=f"{name} at ({x:.3f}, {y:.3f}, {z:.3f})")


def reach_problem(name: str, position: Position) -> str:
    """Empty when the gripper can work at ``position`` (where it goes for ``name``); else why not."""
    x, y, z = position
    if z < TABLE_TOP - 0.01:
        return f"the {name} fell off the table"
    if not REACH[0] <= math.hypot(x, y) <= REACH[1]:
        return f"the {name} is out of the arm's reach"
    return ""


def pick_problem(world: World, name: str) -> str:
    """Why a pick of the block ``name`` at its true pose would not hold it; empty if it would."""
    why = reach_problem(name, world.position(name))
    if why:
        return why
    if math.degrees(world.tilt(name)) > math.degrees(grasp.MAX_GRASP_TILT):
        return f"the {name} lies tilted at {math.degrees(world.tilt(name)):.0f} degrees and cannot be grasped"
    covered = world.blocks_on(name)
    if covered:
        return f"the {covered[0]} is on top of it"
    return ""


def carry_height(world: World) -> float:
    """Grasp-point height for travel: clear of every block in the scene (the held one aside)."""
    held = world.held
    tops = [p[2] + BLOCK_HALF for n, p in world.positions().items() if kind_of(n) == "block" and n != held]
    return max([MIN_CARRY_HEIGHT] + [t + CARRY_CLEARANCE for t in tops])


def pick(world: World, name: str) -> StepOutcome:
    """Go to ``name``'s believed pose, close the gripper, lift: it holds only a block really there."""
    arm = world.arm
    if arm.held is not None:
        return fail(f"cannot pick the {name}: the gripper already holds the {arm.held}")
    if kind_of(name) != "block":
        return fail(f"cannot pick the {name}: only blocks can be picked")
    pose = world.goal_pose(name)
    why = reach_problem(name, pose.position)
    if why:
        return fail(f"cannot pick the {name}: {why}")
    found = grasp.block_at(pose.position, world.positions())
    if found is not None:
        why = pick_problem(world, found)
        if why:
            return fail(f"cannot pick the {found}: {why}")
    x, y, z = pose.position
    arm.set_gripper(GRIPPER_OPEN, steps=0)
    arm.move_to((x, y, carry_height(world)), pose.yaw)
    arm.move_to((x, y, z), pose.yaw, stop=True)
    arm.set_gripper(GRIPPER_CLOSED)
    if found is None:  # a stale pose: the fingers close on air
        arm.move_to((x, y, carry_height(world)), pose.yaw)
        return fail(f"the gripper closed on nothing: the {name} is no longer where it was last located")
    if world.tilt(found) > grasp.SQUARE_TILT:
        square(world, found, pose.yaw)
    arm.attach(found)
    arm.move_to((x, y, carry_height(world)), pose.yaw)
    if math.dist(world.position(found), arm.grasp_point()) > 0.03:
        arm.release()
        world.settle()
        return fail(f"the {found} slipped out of the gripper while lifting")
    if found != name:
        return fail(f"the gripper picked the {found}, which lies where the {name} was last located")
    return StepOutcome(success=True, message=f"holding the {name}")


def square(world: World, name: str, yaw: float) -> None:
    """The closing jaws turn a block that rests on an edge flat between them."""
    scene = world.scene
    quat = pb.getQuaternionFromEuler((0.0, 0.0, yaw))
    pb.resetBasePositionAndOrientation(scene.bodies[name], world.position(name), quat, physicsClientId=scene.client)


def prepare_place(world: World, target: str) -> Carry | StepOutcome:
    """The ``Carry`` of placing the held block on ``target``'s believed pose, or why it cannot start."""
    arm = world.arm
    held = arm.held
    if held is None:
        return fail(f"cannot place on the {target}: the gripper holds nothing")
    if target == held:
        return fail(f"cannot place the {held} on itself")
    pose = world.goal_pose(target)
    why = reach_problem(target, pose.position)
    if why:
        return fail(f"cannot place on the {target}: {why}")
    gx, gy, _ = arm.grasp_point()
    hx, hy, hz = world.position(held)
    gz = carry_height(world)
    tx, ty, _ = pose.position
    over = (tx + gx - hx, ty + gy - hy, gz)
    release = grasp.surface_under(tx, ty, world.positions(), exclude=(held,)) + BLOCK_HALF + RELEASE_GAP + (gz - hz)
    return Carry(held=held, target=target, over=over, release=release)


def place(world: World, carry: Carry) -> StepOutcome:
    """Carry the block over the target, lower it onto what is there, let go, return to rest."""
    arm = world.arm
    over, held, target = carry.over, carry.held, carry.target
    arm.move_to(over)
    arm.move_to((over[0], over[1], carry.release), stop=True)
    arm.release()
    arm.set_gripper(GRIPPER_OPEN, steps=0)
    arm.move_to(HOME_GRASP_POINT)  # the fingers never touch blocks, so no lift is needed first
    world.settle()
    if world.holds(held, target):
        return StepOutcome(success=True, message=f"the {held} is on the {target}")
    return fail(f"the {held} did not end up on the {target}")
