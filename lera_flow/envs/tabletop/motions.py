"""What ``locate``, ``pick`` and ``place`` do in a tabletop ``World``: the arm's motions and their true outcome.

Pick and place go to the pose last located (or the true one, ``poses=true``)
with the friction grasp (``friction``) or the assisted one (``grasp=assisted``);
each returns the ``StepOutcome`` that really happened. Whether a place drops
its block is ``drops``; what the official detector reports is ``detection``.
"""

from __future__ import annotations

import math
import threading

from pydantic import BaseModel, ConfigDict

from lera_flow.envs.base import StepOutcome
from lera_flow.envs.tabletop import friction, grasp
from lera_flow.envs.tabletop.bullet import pb
from lera_flow.envs.tabletop.robot import ARM_JOINTS, GRIPPER_CLOSED, GRIPPER_OPEN, Arm
from lera_flow.envs.tabletop.scene import BLOCK_HALF, TABLE_TOP, Scene, build_scene, kind_of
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


def pick_problem(world: World, name: str, probe: "PickProbe") -> str:
    """Why a pick of the block ``name`` at its true pose would not hold it; empty if it would.

    With the friction grasp the pick is tried in ``probe``, a copy of the world in a second
    physics client: the episode's scene and step count are not touched."""
    why = reach_problem(name, world.position(name))
    if why:
        return why
    if world.options.grasp == "friction":
        return probe.problem(world, name)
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


def pick(world: World, name: str, probe: "PickProbe") -> StepOutcome:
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
    if world.options.grasp == "friction":
        return pick_by_friction(world, name, pose.position)
    found = grasp.block_at(pose.position, world.positions())
    if found is not None:
        why = pick_problem(world, found, probe)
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


def pick_by_friction(world: World, name: str, at: Position) -> StepOutcome:
    """The official pick: hover over ``at``, go down to table height at the fixed yaw, squeeze,
    lift; whatever rose with the fingers is held."""
    arm = world.arm
    x, y, _ = at
    there = grasp.block_at(at, world.positions())
    arm.move_to((x, y, friction.HOVER_HEIGHT), friction.FIXED_YAW)
    friction.open_wide(arm)
    arm.move_to((x, y, friction.PICK_HEIGHT), friction.FIXED_YAW, stop=True)
    friction.squeeze(arm)
    arm.move_to((x, y, friction.HOVER_HEIGHT), friction.FIXED_YAW, stop=True)
    found = friction.held_block(arm.grasp_point(), world.positions())
    if found is None:
        friction.let_go(arm, steps=0)
        world.settle()
        if there is None:
            return fail(f"the gripper closed on nothing: the {name} is no longer where it was last located")
        return fail(f"the gripper could not hold the {there} where it lies")
    arm.held = found
    if found != name:
        return fail(f"the gripper picked the {found}, which lies where the {name} was last located")
    return StepOutcome(success=True, message=f"holding the {name}")


class PickProbe:
    """A physics client of its own where a located friction pick is tried on a copy of a world.

    The copy is rebuilt from scratch for every try (``resetSimulation``), so a try depends on
    nothing that ran in the client before; one probe serves every environment of a process
    (``shared_probe``), one try at a time."""

    def __init__(self) -> None:
        self._scene: Scene | None = None
        self._lock = threading.Lock()

    def problem(self, world: World, name: str) -> str:
        """Why a located friction pick of ``name`` would fail now (empty: it holds); the episode's
        own client is never touched."""
        with self._lock:
            return self._try(world, name)

    def _try(self, world: World, name: str) -> str:
        scene, arm, spec = world.scene, world.arm, world.spec
        copy = build_scene(spec.objects, world.robot_urdf, client=self._scene.client if self._scene else None)
        self._scene = copy
        for body_name, body in scene.bodies.items():
            pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=scene.client)
            pb.resetBasePositionAndOrientation(copy.bodies[body_name], pos, orn, physicsClientId=copy.client)
        trial = Arm(copy, arm.ik)
        for joint, angle in zip(ARM_JOINTS, arm.joints()):
            pb.resetJointState(copy.robot, joint, angle, physicsClientId=copy.client)
        trial.rehome(arm.joints())
        friction.enable(trial, {n: b for n, b in copy.bodies.items() if kind_of(n) == "block"})
        twin = World(scene=copy, arm=trial, spec=spec, options=world.options, robot_urdf=world.robot_urdf,
                     believed=dict(world.believed))
        outcome = pick_by_friction(twin, name, twin.true_pose(name).position)
        return "" if outcome.success else outcome.message

    def close(self) -> None:
        with self._lock:
            if self._scene is not None:
                self._scene.close()
                self._scene = None


_SHARED_PROBE = PickProbe()


def shared_probe() -> PickProbe:
    """The process's pick probe: one more physics client per process, not per environment, so an
    environment still costs one scene (``ENTRY.simulator_mb``). It lives as long as the process."""
    return _SHARED_PROBE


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
    tx, ty, _ = pose.position
    if world.options.grasp == "friction":  # the official carry: the gripper (not the block) over the target
        gz = friction.CARRY_HEIGHT
        over = (tx, ty, gz)
    else:
        gz = carry_height(world)
        over = (tx + gx - hx, ty + gy - hy, gz)
    # the block hangs this far below the grasp point (the assisted grasp: measured from the carry height)
    hang = (arm.grasp_point()[2] if world.options.grasp == "friction" else gz) - hz
    release = grasp.surface_under(tx, ty, world.positions(), exclude=(held,)) + BLOCK_HALF + RELEASE_GAP + hang
    return Carry(held=held, target=target, over=over, release=release)


def place(world: World, carry: Carry) -> StepOutcome:
    """Carry the block over the target, lower it onto what is there, let go, return to rest."""
    arm = world.arm
    over, held, target = carry.over, carry.held, carry.target
    arm.move_to(over)
    arm.move_to((over[0], over[1], carry.release), stop=True)
    if world.options.grasp == "friction":
        friction.let_go(arm)
        arm.move_to((over[0], over[1], friction.HOVER_HEIGHT))  # the fingers touch blocks: rise first
    else:
        arm.release()
        arm.set_gripper(GRIPPER_OPEN, steps=0)
    arm.move_to(world.home_point)  # the assisted grasp's fingers never touch blocks: no lift needed
    world.settle()
    if world.holds(held, target):
        return StepOutcome(success=True, message=f"the {held} is on the {target}")
    return fail(f"the {held} did not end up on the {target}")
