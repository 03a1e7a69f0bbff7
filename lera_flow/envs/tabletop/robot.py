"""Moves the xArm6 of a tabletop scene: joint-space motions to Cartesian grasp poses, gripper, grasp.

Two grasps. By default (``friction``) the finger links collide with the
blocks and hold one by friction alone (``friction``). The assisted grasp
(``--env-opt grasp=assisted``) closes the fingers visually and attaches the
held object to the gripper base link (link 7) by a fixed constraint: PyBullet
ignores the gripper's URDF mimic joints (the six finger joints are driven one
by one, not as a linkage), which makes finger contacts less regular, and the
constraint gives a deterministic grasp while the carried object still
collides with the scene. Constraint frames are relative to the link's centre
of mass (``getLinkState`` [0]/[1]), which is what ``createConstraint`` expects.
"""

from __future__ import annotations

import math
import threading
from typing import Sequence

from lera_flow.envs.tabletop.bullet import pb
from lera_flow.envs.tabletop.bullet import pybullet_data

from lera_flow.envs.tabletop.scene import ROBOT_URDF, TIME_STEP, Scene

ARM_JOINTS = (1, 2, 3, 4, 5, 6)
GRIPPER_JOINTS = (8, 9, 10, 11, 12, 13)
DRIVE_JOINT = 8
"""The left outer knuckle: with ``Arm.follow_drive`` the only gripper motor, the others follow it."""
FOLLOWER_FORCE = 100.0
FINGER_SPEED = 1.0
"""rad/s of the drive joint with ``follow_drive`` (the official gripper's motor runs at 1 rad/s)."""
EE_LINK = 7
GRASP_OFFSET = 0.16
"""The grasp point lies this far along link 7's +z axis."""
GRIPPER_OPEN = 0.0
GRIPPER_CLOSED = 0.42
"""Finger angle that visually touches a 4 cm cube."""

ARM_FORCE = 200.0
GRIPPER_FORCE = 20.0
MAX_JOINT_SPEED = 6.0
"""Average rad/s of the fastest joint along a motion (smoothstep peaks at 1.5x)."""
CARTESIAN_SPEED = 1.4
"""Average m/s of the grasp point along a motion."""
JOINT_SPEED_LIMIT = 10.0
"""Replaces the URDF's 3.14 rad/s motor limit so motions track their profile."""
MIN_MOTION_STEPS = 8
SETTLE_SPEED = 0.05
"""rad/s: the arm counts as stopped below this joint speed."""
MAX_SETTLE_STEPS = 40
HOME_GRASP_POINT = (0.27, 0.0, 0.14)
"""The edge rest pose (``--env-opt home=edge``): behind the workspace as the camera sees it, so the
gripper is in view but hides nothing."""
HOME_CENTRE = (0.42, 0.0, 0.20)
"""The official rest pose: 20 cm above the centre of the (official) layout."""
HOMES = {"centre": HOME_CENTRE, "edge": HOME_GRASP_POINT}
"""``--env-opt home=NAME``."""
IK_ROUNDS = 4
IK_TOLERANCE = 0.001
"""metres: IK refinement stops when the grasp point is this close."""
POSITION_GAIN = 0.5
VELOCITY_GAIN = 1.0


def _down(yaw: float) -> tuple[float, float, float, float]:
    return pb.getQuaternionFromEuler((math.pi, 0.0, yaw))


class Arm:
    """Motion primitives for the scene's robot; every call steps the simulation."""

    def __init__(self, scene: Scene, ik: "InverseKinematics") -> None:
        self.scene = scene
        self.ik = ik
        self.client = scene.client
        self.robot = scene.robot
        self.constraint: int | None = None
        self.held: str | None = None
        self.steps = 0
        """Physics steps taken since the last reset (for profiling and tests)."""
        self.follow_drive = False
        """Drive only ``DRIVE_JOINT`` and make the other finger joints follow its angle before
        every step (the URDF's mimic joints, which PyBullet ignores); the friction grasp sets it."""
        for joint in ARM_JOINTS:
            pb.changeDynamics(self.robot, joint, maxJointVelocity=JOINT_SPEED_LIMIT, physicsClientId=self.client)
        for body in scene.bodies.values():
            for link in (EE_LINK,) + GRIPPER_JOINTS:
                pb.setCollisionFilterPair(self.robot, body, link, -1, 0, physicsClientId=self.client)

    # -- state -------------------------------------------------------------
    def joints(self) -> list[float]:
        states = pb.getJointStates(self.robot, ARM_JOINTS, physicsClientId=self.client)
        return [s[0] for s in states]

    def joint_speed(self) -> float:
        states = pb.getJointStates(self.robot, ARM_JOINTS, physicsClientId=self.client)
        return max(abs(s[1]) for s in states)

    def grasp_point(self) -> tuple[float, float, float]:
        state = pb.getLinkState(self.robot, EE_LINK, computeForwardKinematics=1, physicsClientId=self.client)
        pos, orn = state[4], state[5]
        offset, _ = pb.multiplyTransforms(pos, orn, (0.0, 0.0, GRASP_OFFSET), (0, 0, 0, 1))
        return tuple(offset)  # type: ignore[return-value]

    # -- set-up ------------------------------------------------------------
    def solve(self, grasp_point: Sequence[float], yaw: float) -> list[float]:
        """Joint angles that put the grasp point at ``grasp_point``, gripper down."""
        return self.ik.solve(grasp_point, yaw, seed=self.joints())

    def rehome(self, joints: Sequence[float]) -> None:
        """Detach, open the gripper and put motor targets on ``joints`` (call before restoreState)."""
        self.release()
        self._drive_arm(joints)
        self._drive_gripper(GRIPPER_OPEN)
        self.steps = 0

    # -- motion ------------------------------------------------------------
    def _drive_arm(self, q: Sequence[float], qd: Sequence[float] | None = None) -> None:
        """Position targets with velocity feed-forward (``qd``) for tight tracking."""
        pb.setJointMotorControlArray(
            self.robot,
            ARM_JOINTS,
            pb.POSITION_CONTROL,
            targetPositions=list(q),
            targetVelocities=list(qd) if qd is not None else [0.0] * 6,
            forces=[ARM_FORCE] * 6,
            positionGains=[POSITION_GAIN] * 6,
            velocityGains=[VELOCITY_GAIN] * 6,
            physicsClientId=self.client,
        )

    def _drive_gripper(self, angle: float, force: float = GRIPPER_FORCE, speed: float = FINGER_SPEED) -> None:
        if self.follow_drive:
            pb.setJointMotorControl2(self.robot, DRIVE_JOINT, pb.POSITION_CONTROL, targetPosition=angle,
                                     force=force, maxVelocity=speed, physicsClientId=self.client)
            return
        pb.setJointMotorControlArray(
            self.robot,
            GRIPPER_JOINTS,
            pb.POSITION_CONTROL,
            targetPositions=[angle] * 6,
            forces=[GRIPPER_FORCE] * 6,
            physicsClientId=self.client,
        )

    def step(self, n: int = 1) -> None:
        followers = GRIPPER_JOINTS[1:]
        for _ in range(n):
            if self.follow_drive:
                angle = pb.getJointState(self.robot, DRIVE_JOINT, physicsClientId=self.client)[0]
                pb.setJointMotorControlArray(
                    self.robot, followers, pb.POSITION_CONTROL, targetPositions=[angle] * len(followers),
                    forces=[FOLLOWER_FORCE] * len(followers), positionGains=[1.0] * len(followers),
                    physicsClientId=self.client,
                )
            pb.stepSimulation(physicsClientId=self.client)
        self.steps += n

    def move_to(
        self,
        grasp_point: Sequence[float],
        yaw: float = 0.0,
        *,
        stop: bool = False,
        speed: float = MAX_JOINT_SPEED,
        cartesian_speed: float = CARTESIAN_SPEED,
        until: float = 1.0,
    ) -> None:
        """Smooth joint-space motion to the pose; with ``stop``, wait until the arm is still.

        ``until`` < 1 ends the motion that far through its duration, the arm still moving
        (``coast`` lets it slow down)."""
        q0 = self.joints()
        q1 = self.solve(grasp_point, yaw)
        span = max(abs(b - a) for a, b in zip(q0, q1))
        travel = math.dist(self.grasp_point(), grasp_point)
        n = max(
            MIN_MOTION_STEPS,
            math.ceil(span / (speed * TIME_STEP)),
            math.ceil(travel / (cartesian_speed * TIME_STEP)),
        )
        duration = n * TIME_STEP
        for i in range(1, math.ceil(n * until) + 1):
            u = i / n
            s = u * u * (3.0 - 2.0 * u)  # smoothstep: zero speed at both ends
            ds = 6.0 * u * (1.0 - u) / duration
            self._drive_arm([a + (b - a) * s for a, b in zip(q0, q1)], [(b - a) * ds for a, b in zip(q0, q1)])
            self.step()
        if stop:
            self.stop()

    def coast(self, steps: int) -> None:
        """Hold the joints where they are now and step: a moving arm comes to a stop at once (a
        longer glide flings released blocks into their targets and off the table)."""
        self._drive_arm(self.joints())
        self.step(steps)

    def stop(self) -> None:
        """Step until the arm's joint speeds are near zero (bounded)."""
        for _ in range(MAX_SETTLE_STEPS):
            if self.joint_speed() < SETTLE_SPEED:
                return
            self.step()

    def set_gripper(self, angle: float, steps: int = 6) -> None:
        self._drive_gripper(angle)
        self.step(steps)

    # -- grasp -------------------------------------------------------------
    def attach(self, name: str) -> None:
        """Fix ``name`` to the gripper where it is now (frames relative to link 7's COM)."""
        body = self.scene.bodies[name]
        link = pb.getLinkState(self.robot, EE_LINK, computeForwardKinematics=1, physicsClientId=self.client)
        com_pos, com_orn = link[0], link[1]
        obj_pos, obj_orn = pb.getBasePositionAndOrientation(body, physicsClientId=self.client)
        inv_pos, inv_orn = pb.invertTransform(com_pos, com_orn)
        rel_pos, rel_orn = pb.multiplyTransforms(inv_pos, inv_orn, obj_pos, obj_orn)
        self.constraint = pb.createConstraint(
            self.robot,
            EE_LINK,
            body,
            -1,
            pb.JOINT_FIXED,
            (0, 0, 0),
            rel_pos,
            (0, 0, 0),
            rel_orn,
            (0, 0, 0, 1),
            physicsClientId=self.client,
        )
        pb.changeConstraint(self.constraint, maxForce=200.0, physicsClientId=self.client)
        self.held = name

    def release(self) -> None:
        if self.constraint is not None:
            pb.removeConstraint(self.constraint, physicsClientId=self.client)
        self.constraint = None
        self.held = None


class InverseKinematics:
    """IK on a private copy of the robot in its own DIRECT client.

    PyBullet's IK starts from the body's current configuration; a private copy
    can be reset to a seed and refined a few times without touching the
    simulated robot, which makes solutions accurate (< 1 mm) and repeatable.
    """

    def __init__(self, urdf: str = ROBOT_URDF) -> None:
        self.client = pb.connect(pb.DIRECT)
        self.robot = _load_robot(self.client, urdf)
        self._lock = threading.RLock()
        """Environments of one process share a solver (``shared_ik``), from several threads."""

    def _set(self, q: Sequence[float]) -> None:
        for joint, angle in zip(ARM_JOINTS, q):
            pb.resetJointState(self.robot, joint, angle, physicsClientId=self.client)

    def grasp_point(self, q: Sequence[float]) -> tuple[float, float, float]:
        with self._lock:
            self._set(q)
            state = pb.getLinkState(self.robot, EE_LINK, computeForwardKinematics=1, physicsClientId=self.client)
        point, _ = pb.multiplyTransforms(state[4], state[5], (0.0, 0.0, GRASP_OFFSET), (0, 0, 0, 1))
        return tuple(point)  # type: ignore[return-value]

    def solve(self, grasp_point: Sequence[float], yaw: float, seed: Sequence[float]) -> list[float]:
        """Joint angles from ``seed`` (the answer depends on nothing else: the copy is reset first)."""
        with self._lock:
            return self._solve(grasp_point, yaw, seed)

    def _solve(self, grasp_point: Sequence[float], yaw: float, seed: Sequence[float]) -> list[float]:
        orn = _down(yaw)
        link_pos = (grasp_point[0], grasp_point[1], grasp_point[2] + GRASP_OFFSET)
        q = list(seed)
        for _ in range(IK_ROUNDS):
            self._set(q)
            q = list(
                pb.calculateInverseKinematics(
                    self.robot,
                    EE_LINK,
                    link_pos,
                    orn,
                    maxNumIterations=50,
                    residualThreshold=1e-5,
                    physicsClientId=self.client,
                )[:6]
            )
            if math.dist(self.grasp_point(q), grasp_point) < IK_TOLERANCE:
                break
        return q

    def close(self) -> None:
        if pb.isConnected(self.client):
            pb.disconnect(self.client)


_SHARED: dict[str, InverseKinematics] = {}
_SHARED_LOCK = threading.Lock()


def shared_ik(urdf: str = ROBOT_URDF) -> InverseKinematics:
    """The process's solver for ``urdf``: its private client (~36 MiB) serves every environment
    of the process, so one more environment costs only its own scene. It lives as long as the process."""
    with _SHARED_LOCK:
        if urdf not in _SHARED or not pb.isConnected(_SHARED[urdf].client):
            _SHARED[urdf] = InverseKinematics(urdf)
        return _SHARED[urdf]


def _load_robot(client: int, urdf: str) -> int:
    pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
    return pb.loadURDF(urdf, useFixedBase=True, physicsClientId=client)
