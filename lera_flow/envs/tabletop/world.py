"""One built tabletop scenario: its scene, arm and beliefs, and its true state read from PyBullet.

``World`` answers where things are, what rests on what, whether a goal pair
holds, and steps the scene until it is at rest. It decides nothing about
actions (``motions``, ``drops``) and shows nothing to a replanner (``hints``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pydantic import BaseModel, ConfigDict

from lera_flow.envs.base import GoalStatus
from lera_flow.envs.tabletop import checker, friction, grasp
from lera_flow.envs.tabletop.bullet import pb
from lera_flow.envs.tabletop.layout import Pose
from lera_flow.envs.tabletop.options import TabletopOptions
from lera_flow.envs.tabletop.planner import TABLE, SymbolicState
from lera_flow.envs.tabletop.robot import ARM_JOINTS, HOMES, Arm, InverseKinematics
from lera_flow.envs.tabletop.scene import BLOCK_HALF, TABLE_TOP, Scene, build_scene, kind_of
from lera_flow.envs.tabletop.tasks import TaskSpec

Position = tuple[float, float, float]

SETTLE_MAX_STEPS = 160
SETTLE_CHECK_EVERY = 4
SETTLE_LINEAR = 0.01
SETTLE_ANGULAR = 0.2


class BelievedPose(BaseModel):
    """Where the robot thinks an object is: its pose when it was last located."""

    model_config = ConfigDict(frozen=True)

    position: Position
    yaw: float = 0.0


@dataclass
class World:
    """The scene of one scenario, the arm that moves in it and where the robot believes things are."""

    scene: Scene
    arm: Arm
    spec: TaskSpec
    options: TabletopOptions
    robot_urdf: str
    believed: dict[str, BelievedPose] = field(default_factory=dict)

    # -- poses -------------------------------------------------------------
    def position(self, name: str) -> Position:
        pos, _ = pb.getBasePositionAndOrientation(self.scene.bodies[name], physicsClientId=self.scene.client)
        return (float(pos[0]), float(pos[1]), float(pos[2]))

    def positions(self) -> dict[str, Position]:
        return {name: self.position(name) for name in self.spec.objects}

    def orientation(self, name: str) -> tuple[float, float, float, float]:
        _, orn = pb.getBasePositionAndOrientation(self.scene.bodies[name], physicsClientId=self.scene.client)
        return orn  # type: ignore[return-value]

    def true_pose(self, name: str) -> BelievedPose:
        yaw = pb.getEulerFromQuaternion(self.orientation(name))[2]
        return BelievedPose(position=self.position(name), yaw=(yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4)

    def goal_pose(self, name: str) -> BelievedPose:
        """Where an action on ``name`` goes: the believed pose (official) or the true one."""
        return self.believed[name] if self.options.poses == "believed" else self.true_pose(name)

    def tilt(self, name: str) -> float:
        matrix = pb.getMatrixFromQuaternion(self.orientation(name))
        axes = [(matrix[0 + i], matrix[3 + i], matrix[6 + i]) for i in range(3)]
        return grasp.tilt(axes)

    @property
    def home_point(self) -> Position:
        """Where the gripper rests (``--env-opt home``)."""
        return HOMES[self.options.home]

    def locate_all(self) -> None:
        """Believe every object where it is (the official runner does so when an episode starts)."""
        self.believed = {name: self.true_pose(name) for name in self.spec.objects}

    # -- what rests on what ---------------------------------------------------
    @property
    def held(self) -> str | None:
        return self.arm.held

    def holds(self, obj: str, support: str) -> bool:
        """The goal pair ``obj`` on ``support`` holds (a block in the gripper is on nothing)."""
        if self.held == obj:
            return False
        return checker.on_top(self.position(obj), self.position(support), kind_of(support))

    def goal_status(self) -> tuple[GoalStatus, ...]:
        return tuple(GoalStatus(goal=str(g), satisfied=self.holds(g.obj, g.support)) for g in self.spec.goals)

    def goals_hold(self) -> bool:
        return all(s.satisfied for s in self.goal_status())

    def blocks_on(self, name: str) -> list[str]:
        """Blocks resting right on ``name`` (a block)."""
        held = self.held
        pos = self.positions()
        return [
            b
            for b in self.spec.objects
            if kind_of(b) == "block" and b not in (name, held) and checker.rests_directly_on(pos[b], pos[name])
        ]

    def symbolic_state(self) -> SymbolicState:
        """What rests on what, read from the true poses."""
        held = self.held
        pos = self.positions()
        blocks = [o for o in self.spec.objects if kind_of(o) == "block" and o != held]
        bowls = [o for o in self.spec.objects if kind_of(o) == "bowl"]
        supports: dict[str, str] = {}
        for b in blocks:
            under = [c for c in blocks if c != b and checker.rests_directly_on(pos[b], pos[c])]
            if under:
                supports[b] = min(under, key=lambda c: pos[b][2] - pos[c][2])
                continue
            bowl = next((w for w in bowls if checker.on_bowl(pos[b], pos[w])), None)
            supports[b] = bowl if bowl is not None else TABLE
        return SymbolicState(supports=supports, held=held)

    # -- physics -------------------------------------------------------------
    def settle(self) -> None:
        """Step until every object is at rest (bounded)."""
        client = self.scene.client
        bodies = [self.scene.bodies[name] for name in self.spec.objects if kind_of(name) == "block"]
        for _ in range(0, SETTLE_MAX_STEPS, SETTLE_CHECK_EVERY):
            self.arm.step(SETTLE_CHECK_EVERY)
            moving = False
            for body in bodies:
                lin, ang = pb.getBaseVelocity(body, physicsClientId=client)
                if max(map(abs, lin)) > SETTLE_LINEAR or max(map(abs, ang)) > SETTLE_ANGULAR:
                    moving = True
                    break
            if not moving:
                return


def build_scene_and_arm(
    spec: TaskSpec, robot_urdf: str, ik: InverseKinematics, home: tuple[float, ...], client: int | None,
    grasp_kind: str,
) -> tuple[Scene, Arm]:
    """A fresh world with ``spec``'s objects in ``client`` (None: a new one), the arm at ``home``,
    the finger pads touching the blocks when ``grasp_kind`` is ``"friction"``."""
    scene = build_scene(spec.objects, robot_urdf, client=client)
    arm = Arm(scene, ik)
    if grasp_kind == "friction":
        friction.enable(arm, {n: b for n, b in scene.bodies.items() if kind_of(n) == "block"})
    for joint, angle in zip(ARM_JOINTS, home):
        pb.resetJointState(scene.robot, joint, angle, physicsClientId=scene.client)
    arm.rehome(home)
    return scene, arm


def put(scene: Scene, name: str, pose: Pose) -> None:
    """Put ``name`` at its start pose (on the table)."""
    z = TABLE_TOP + (BLOCK_HALF if kind_of(name) == "block" else 0.0)
    orn = pb.getQuaternionFromEuler((0.0, 0.0, pose.yaw))
    pb.resetBasePositionAndOrientation(scene.bodies[name], (pose.x, pose.y, z), orn, physicsClientId=scene.client)
