"""``TabletopEnv``: the LERa PyBullet tabletop experiment behind the ``Environment`` protocol.

Executes ``locate``/``pick``/``place``/``done`` with real carrying physics as
the official code does: pick and place go to the pose last located, each of
the first ``drop_places`` place calls drops the held block half-way with
``drop_probability`` (it falls where physics puts it), and every step reports
its true outcome beside the official detector's verdict. Renders frames on
demand and builds privileged reference hints. Reset rebuilds the world in
the environment's one physics client (``resetSimulation``, ~30 ms): PyBullet's
broadphase keeps a pair cache and a clean-up cursor that ``restoreState``
does not reset, and their history changes contact-solver results in the last
bits, which a drop's tumble amplifies. Rebuilt, a scenario's outcome never
depends on what ran before it in the process.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict

from lera_flow.envs.base import EnvironmentBase, GoalStatus, Observation, StepOutcome, Task
from lera_flow.envs.tabletop import checker, grasp
from lera_flow.envs.tabletop.bullet import pb
from lera_flow.envs.tabletop.camera import CameraSpec, add_noise, encode_png, render_rgb
from lera_flow.envs.tabletop.detection import OfficialDetector
from lera_flow.envs.tabletop.layout import Pose, drop_point, sample_start_poses
from lera_flow.envs.tabletop.lowpoly import lowpoly_urdf
from lera_flow.envs.tabletop.options import TabletopOptions
from lera_flow.envs.tabletop.planner import TABLE, Move, SymbolicState, plan_moves
from lera_flow.envs.tabletop.robot import (
    ARM_JOINTS,
    GRIPPER_CLOSED,
    GRIPPER_OPEN,
    HOME_GRASP_POINT,
    Arm,
    InverseKinematics,
    shared_ik,
)
from lera_flow.envs.tabletop.scene import BLOCK_HALF, ROBOT_URDF, TABLE_TOP, Scene, build_scene, kind_of
from lera_flow.envs.tabletop.tasks import TASK_SPECS, TaskSpec, tasks_worded
from lera_flow.errors import SimulationError, UsageError
from lera_flow.messages import Image, ReferenceHints
from lera_flow.schemas.plan import Action, Plan

MIN_CARRY_HEIGHT = 0.10
"""Lowest grasp-point height for travel (keeps the gripper in the camera frame)."""
CARRY_CLEARANCE = 0.05
"""Travel height above the highest block top: a held cube clears every stack by 3 cm."""
RELEASE_GAP = 0.006
"""A placed object is let go this far above its support."""
REACH = (0.18, 0.66)
"""Horizontal distance from the robot base the gripper can work at (metres)."""
DROP_PAUSE_STEPS = 240
"""After letting a block go mid-carry the arm stays still this long (1 s at 1/240 s; the
official code pauses 240 steps of 1/480 s), then carries on to the target."""
STALE_DISTANCE = 0.01
"""A belief this far from the true position counts as stale (for the reference hints' facts)."""
SETTLE_MAX_STEPS = 160
SETTLE_CHECK_EVERY = 4
SETTLE_LINEAR = 0.01
SETTLE_ANGULAR = 0.2
START_SETTLE_STEPS = 4
STREAMS = {"poses": 0, "drops": 1, "render": 2}
"""Independent random streams per scenario: ``default_rng([seed, stream])``."""

Position = tuple[float, float, float]


def scenario_seed(task_id: int, run: int) -> int:
    return 100 * task_id + run


def _render_action(action: Action) -> str:
    try:
        from lera_flow.schemas.render import render_action
    except ImportError:  # the schemas package may not provide it yet
        return str(action)
    return render_action(action)


class BelievedPose(BaseModel):
    """Where the robot thinks an object is: its pose when it was last located."""

    model_config = ConfigDict(frozen=True)

    position: Position
    yaw: float = 0.0


class DropRecord(BaseModel):
    """One injected drop: where the gripper let the block go and where physics put it."""

    model_config = ConfigDict(frozen=True)

    block: str
    target: str
    believed: Position
    """Where the robot believes the block is (its pose when last located): a pick goes there."""
    gripper: Position
    """The grasp point when the block was let go."""
    released: Position
    """The block's centre when it was let go."""
    landed: Position
    """The block's centre after the scene came to rest."""
    pick_problem: str = ""
    """Why a located pick could not grasp it where it landed (empty: it can be picked)."""


class TabletopEnv(EnvironmentBase):
    """The tabletop environment; one instance per process (scenes are cached inside)."""

    name = "tabletop"

    def __init__(
        self,
        options: TabletopOptions | None = None,
        *,
        camera: CameraSpec | None = None,
        **values: object,
    ) -> None:
        """``options`` (or its fields as keywords, e.g. ``TabletopEnv(drops=False)``)."""
        if options is None or values:
            from lera_flow.options import validate_options

            base = options.model_dump() if options is not None else {}
            options = validate_options({**base, **values}, TabletopOptions, flag="--env-opt",
                                       owner="environment 'tabletop'")
        self.options = options
        self.drops = options.drops
        self.drop_probability = options.drop_probability
        self.drop_places = options.drop_places
        self.render_noise = options.render_noise
        self.camera = camera or CameraSpec()
        self.lowpoly_robot = options.lowpoly_robot
        self._ik: InverseKinematics | None = None
        self._home: tuple[float, ...] = ()
        self._scene: Scene | None = None
        self._arm: Arm | None = None
        self._spec: TaskSpec | None = None
        self.place_calls = 0
        self.drop_count = 0
        self.drop_log: list[DropRecord] = []
        """Every drop of the current scenario, in order."""
        self._believed: dict[str, BelievedPose] = {}
        self._detector = OfficialDetector()
        self._last: tuple[Action, StepOutcome] | None = None
        self._rng: dict[str, np.random.Generator] = {}

    # -- protocol ----------------------------------------------------------
    def tasks(self) -> Sequence[Task]:
        return tasks_worded(self.options.task_text)

    def _reset(self, task_id: int, run: int) -> Task:
        if task_id not in TASK_SPECS:
            raise UsageError(f"unknown tabletop task {task_id} (tasks are 1..{len(TASK_SPECS)})")
        if run < 0:
            raise UsageError(f"run must be >= 0 (got {run})")
        spec = TASK_SPECS[task_id]
        scene, arm = self._build(spec.objects)
        seed = scenario_seed(task_id, run)
        self._rng = {name: np.random.default_rng([seed, stream]) for name, stream in STREAMS.items()}
        poses = sample_start_poses(spec.objects, self._rng["poses"])
        for name in spec.objects:
            self._put(scene, name, poses[name])
        arm.step(START_SETTLE_STEPS)
        arm.steps = 0
        self._scene, self._arm, self._spec = scene, arm, spec
        self.place_calls = 0
        self.drop_count = 0
        self.drop_log = []
        # the official runner locates every object when the episode starts
        self._believed = {name: self._true_pose(name) for name in spec.objects}
        self._detector.reset()
        self._last = None
        task = tasks_worded(self.options.task_text)[task_id - 1]
        return task.model_copy(update={"info": {"seed": seed, "run": run}})

    def execute(self, action: Action) -> StepOutcome:
        spec = self._require()
        handlers = {"locate": self._locate, "pick": self._pick, "place": self._place}
        known = False
        if action.name == self.done_action:
            known = not action.args
            outcome = self.done_outcome(action)
        elif action.name not in handlers:
            outcome = self._fail(f"unknown action {action.name!r} (tabletop actions: locate, pick, place, done)")
        elif len(action.args) != 1:
            if action.name == "place":
                self._count_place()
            outcome = self._fail(f"{action.name} takes one object (got {action})")
        elif action.args[0] not in spec.objects:
            if action.name == "place":
                self._count_place()
            outcome = self._fail(f"there is no {action.args[0]!r} in this scene (objects: {', '.join(spec.objects)})")
        else:
            known = True
            outcome = handlers[action.name](action.args[0])
        if known and self.options.detection == "official":
            reported = self._detector.report(action, on_top=self._holds, goals_hold=self._all_goals_hold)
            if reported != outcome.success:
                outcome = outcome.model_copy(update={"reported": reported})
        self._last = (action, outcome)
        return outcome

    def goal_status(self) -> tuple[GoalStatus, ...]:
        spec = self._require()
        return tuple(GoalStatus(goal=str(g), satisfied=self._holds(g.obj, g.support)) for g in spec.goals)

    def observe(self, *, image: bool) -> Observation:
        arm = self._require_arm()
        text = f"gripper: holding the {arm.held}" if arm.held else "gripper: empty"
        return Observation(text=text, image=self.render() if image else None)

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        spec = self._require()
        state = self.symbolic_state()
        blocks = [o for o in spec.objects if kind_of(o) == "block"]
        bowls = [o for o in spec.objects if kind_of(o) == "bowl"]
        moves = plan_moves(state, spec.goals, blocks, bowls)
        # no plan can exist only for states the protocol never reaches (e.g. a block off the table)
        plan = self._moves_to_plan(moves) if moves is not None else list(remaining_plan)
        return ReferenceHints(
            plan=tuple(_render_action(a) for a in plan),
            facts=self._facts(state),
            failure=self._failure_of(failed_action),
        )

    def _failure_of(self, failed_action: Action | None) -> str:
        """What really happened to ``failed_action`` (the last executed action, normally)."""
        if failed_action is None or self._last is None or self._last[0] != failed_action:
            return ""
        outcome = self._last[1]
        if outcome.success:  # reported as failed, but it worked
            return f"{failed_action} actually succeeded ({outcome.message})"
        return outcome.message

    def close(self) -> None:
        if self._scene is not None:
            self._scene.close()
        self._ik = None  # the process's shared solver (robot.shared_ik) stays for the next environment
        self._scene = self._arm = None

    # -- public extras (tests, benchmark, docs) -----------------------------
    def render(self) -> Image:
        scene = self._require_scene()
        rgb = render_rgb(scene.client, self.camera)
        rgb = add_noise(rgb, self.render_noise, self._rng["render"])
        return encode_png(rgb)

    def position(self, name: str) -> Position:
        scene = self._require_scene()
        pos, _ = pb.getBasePositionAndOrientation(scene.bodies[name], physicsClientId=scene.client)
        return (float(pos[0]), float(pos[1]), float(pos[2]))

    def positions(self) -> dict[str, Position]:
        return {name: self.position(name) for name in self._require().objects}

    def believed(self, name: str) -> BelievedPose:
        """Where pick and place would go for ``name``: its pose when last located."""
        self._require()
        return self._believed[name]

    @property
    def held(self) -> str | None:
        return self._require_arm().held

    @property
    def physics_steps(self) -> int:
        return self._require_arm().steps

    def pick_problem(self, name: str) -> str:
        """Why a pick of the block ``name`` at its true pose would not hold it; empty if it would."""
        why = self._reach_problem(name, self.position(name))
        if why:
            return why
        if math.degrees(self._tilt(name)) > math.degrees(grasp.MAX_GRASP_TILT):
            return f"the {name} lies tilted at {math.degrees(self._tilt(name)):.0f} degrees and cannot be grasped"
        covered = self._blocks_on(name)
        if covered:
            return f"the {covered[0]} is on top of it"
        return ""

    def symbolic_state(self) -> SymbolicState:
        """What rests on what, read from the true poses."""
        spec = self._require()
        held = self.held
        pos = self.positions()
        blocks = [o for o in spec.objects if kind_of(o) == "block" and o != held]
        bowls = [o for o in spec.objects if kind_of(o) == "bowl"]
        supports: dict[str, str] = {}
        for b in blocks:
            under = [c for c in blocks if c != b and checker.rests_directly_on(pos[b], pos[c])]
            if under:
                supports[b] = min(under, key=lambda c: pos[b][2] - pos[c][2])
                continue
            bowl = next((w for w in bowls if checker.on_bowl(pos[b], pos[w])), None)
            supports[b] = bowl if bowl is not None else TABLE
        return SymbolicState(supports=supports, held=held)

    # -- scenes ------------------------------------------------------------
    def _build(self, objects: tuple[str, ...]) -> tuple[Scene, Arm]:
        """A fresh world with ``objects`` in this environment's client, the arm at home."""
        robot_urdf = lowpoly_urdf() if self.lowpoly_robot else ROBOT_URDF
        if self._ik is None:
            self._ik = shared_ik(robot_urdf)
            self._home = tuple(self._ik.solve(HOME_GRASP_POINT, 0.0, seed=[0.0] * 6))
        scene = build_scene(objects, robot_urdf, client=self._scene.client if self._scene else None)
        arm = Arm(scene, self._ik)
        for joint, angle in zip(ARM_JOINTS, self._home):
            pb.resetJointState(scene.robot, joint, angle, physicsClientId=scene.client)
        arm.rehome(self._home)
        return scene, arm

    @staticmethod
    def _put(scene: Scene, name: str, pose: Pose) -> None:
        """Put ``name`` at its start pose (on the table)."""
        z = TABLE_TOP + (BLOCK_HALF if kind_of(name) == "block" else 0.0)
        orn = pb.getQuaternionFromEuler((0.0, 0.0, pose.yaw))
        pb.resetBasePositionAndOrientation(scene.bodies[name], (pose.x, pose.y, z), orn, physicsClientId=scene.client)

    def _require(self) -> TaskSpec:
        if self._spec is None:
            raise SimulationError("call reset(task_id, run) before using the tabletop environment")
        return self._spec

    def _require_scene(self) -> Scene:
        self._require()
        assert self._scene is not None
        return self._scene

    def _require_arm(self) -> Arm:
        self._require()
        assert self._arm is not None
        return self._arm

    # -- poses -------------------------------------------------------------
    def _orientation(self, name: str) -> tuple[float, float, float, float]:
        scene = self._require_scene()
        _, orn = pb.getBasePositionAndOrientation(scene.bodies[name], physicsClientId=scene.client)
        return orn  # type: ignore[return-value]

    def _true_pose(self, name: str) -> BelievedPose:
        yaw = pb.getEulerFromQuaternion(self._orientation(name))[2]
        return BelievedPose(position=self.position(name), yaw=(yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4)

    def _goal_pose(self, name: str) -> BelievedPose:
        """Where an action on ``name`` goes: the believed pose (official) or the true one."""
        return self._believed[name] if self.options.poses == "believed" else self._true_pose(name)

    def _tilt(self, name: str) -> float:
        matrix = pb.getMatrixFromQuaternion(self._orientation(name))
        axes = [(matrix[0 + i], matrix[3 + i], matrix[6 + i]) for i in range(3)]
        return grasp.tilt(axes)

    # -- actions -----------------------------------------------------------
    @staticmethod
    def _fail(message: str, fault: str = "") -> StepOutcome:
        return StepOutcome(success=False, message=message, fault=fault)

    def _count_place(self) -> bool:
        """Count a place call; True when this call drops the held object."""
        self.place_calls += 1
        if not self.drops or self.place_calls > self.drop_places:
            return False
        return bool(self._rng["drops"].random() < self.drop_probability)

    def _locate(self, name: str) -> StepOutcome:
        self._believed[name] = pose = self._true_pose(name)
        x, y, z = pose.position
        return StepOutcome(success=True, message=f"{name} at ({x:.3f}, {y:.3f}, {z:.3f})")

    @staticmethod
    def _reach_problem(name: str, position: Position) -> str:
        """Empty when the gripper can work at ``position`` (where it goes for ``name``); else why not."""
        x, y, z = position
        if z < TABLE_TOP - 0.01:
            return f"the {name} fell off the table"
        if not REACH[0] <= math.hypot(x, y) <= REACH[1]:
            return f"the {name} is out of the arm's reach"
        return ""

    def _blocks_on(self, name: str) -> list[str]:
        """Blocks resting right on ``name`` (a block)."""
        spec = self._require()
        held = self.held
        pos = self.positions()
        return [
            b
            for b in spec.objects
            if kind_of(b) == "block" and b not in (name, held) and checker.rests_directly_on(pos[b], pos[name])
        ]

    def _pick(self, name: str) -> StepOutcome:
        """Go to ``name``'s believed pose, close the gripper, lift: it holds only a block really there."""
        arm = self._require_arm()
        if arm.held is not None:
            return self._fail(f"cannot pick the {name}: the gripper already holds the {arm.held}")
        if kind_of(name) != "block":
            return self._fail(f"cannot pick the {name}: only blocks can be picked")
        pose = self._goal_pose(name)
        why = self._reach_problem(name, pose.position)
        if why:
            return self._fail(f"cannot pick the {name}: {why}")
        found = grasp.block_at(pose.position, self.positions())
        if found is not None:
            why = self.pick_problem(found)
            if why:
                return self._fail(f"cannot pick the {found}: {why}")
        x, y, z = pose.position
        arm.set_gripper(GRIPPER_OPEN, steps=0)
        arm.move_to((x, y, self._carry_height()), pose.yaw)
        arm.move_to((x, y, z), pose.yaw, stop=True)
        arm.set_gripper(GRIPPER_CLOSED)
        if found is None:  # a stale pose: the fingers close on air
            arm.move_to((x, y, self._carry_height()), pose.yaw)
            return self._fail(
                f"the gripper closed on nothing: the {name} is no longer where it was last located"
            )
        if self._tilt(found) > grasp.SQUARE_TILT:
            self._square(found, pose.yaw)
        arm.attach(found)
        arm.move_to((x, y, self._carry_height()), pose.yaw)
        if math.dist(self.position(found), arm.grasp_point()) > 0.03:
            arm.release()
            self._settle()
            return self._fail(f"the {found} slipped out of the gripper while lifting")
        if found != name:
            return self._fail(f"the gripper picked the {found}, which lies where the {name} was last located")
        return StepOutcome(success=True, message=f"holding the {name}")

    def _square(self, name: str, yaw: float) -> None:
        """The closing jaws turn a block that rests on an edge flat between them."""
        scene = self._require_scene()
        quat = pb.getQuaternionFromEuler((0.0, 0.0, yaw))
        pb.resetBasePositionAndOrientation(scene.bodies[name], self.position(name), quat, physicsClientId=scene.client)

    def _carry_height(self) -> float:
        """Grasp-point height for travel: clear of every block in the scene (the held one aside)."""
        held = self.held
        tops = [p[2] + BLOCK_HALF for n, p in self.positions().items() if kind_of(n) == "block" and n != held]
        return max([MIN_CARRY_HEIGHT] + [t + CARRY_CLEARANCE for t in tops])

    def _place(self, target: str) -> StepOutcome:
        """Carry over ``target``'s believed pose, lower onto what is there, let go, return to rest;
        or let go half-way (a drop) and carry on."""
        drop = self._count_place()  # every place call counts, even one that fails below
        arm = self._require_arm()
        held = arm.held
        if held is None:
            return self._fail(f"cannot place on the {target}: the gripper holds nothing")
        if target == held:
            return self._fail(f"cannot place the {held} on itself")
        pose = self._goal_pose(target)
        why = self._reach_problem(target, pose.position)
        if why:
            return self._fail(f"cannot place on the {target}: {why}")
        gx, gy, _ = arm.grasp_point()
        hx, hy, hz = self.position(held)
        gz = self._carry_height()
        tx, ty, _ = pose.position
        over = (tx + gx - hx, ty + gy - hy, gz)
        if drop:
            return self._drop(held, target, over)
        positions = self.positions()
        release = grasp.surface_under(tx, ty, positions, exclude=(held,)) + BLOCK_HALF + RELEASE_GAP + (gz - hz)
        arm.move_to(over)
        arm.move_to((over[0], over[1], release), stop=True)
        arm.release()
        arm.set_gripper(GRIPPER_OPEN, steps=0)
        arm.move_to(HOME_GRASP_POINT)  # the fingers never touch blocks, so no lift is needed first
        self._settle()
        if self._holds(held, target):
            return StepOutcome(success=True, message=f"the {held} is on the {target}")
        return self._fail(f"the {held} did not end up on the {target}")

    def _drop(self, held: str, target: str, over: Position) -> StepOutcome:
        """The injected failure: let ``held`` go half-way to ``over`` with the arm still, then carry on."""
        arm = self._require_arm()
        start = arm.grasp_point()
        if self.options.drop_landing == "free_spot":
            hx, hy, _ = self.position(held)
            others = {n: p[:2] for n, p in self.positions().items() if n != held}
            px, py = drop_point((hx, hy), (over[0] - start[0] + hx, over[1] - start[1] + hy), others)
            release_at = (px + start[0] - hx, py + start[1] - hy, over[2])
        else:
            release_at = tuple((a + b) / 2 for a, b in zip(start, over))
        arm.move_to(release_at, stop=True)  # stop before letting go
        gripper, released = arm.grasp_point(), self.position(held)
        arm.release()
        arm.set_gripper(GRIPPER_OPEN, steps=0)  # the fingers open on the way
        if self.options.drop_landing == "physical":
            arm.step(DROP_PAUSE_STEPS)  # the official arm holds still while the block falls
            arm.move_to(over)  # ... and then carries on to the target with an empty gripper
        arm.move_to(HOME_GRASP_POINT)  # back to rest: the camera sees the scene and the empty gripper
        self._settle()
        self.drop_count += 1
        landed = self.position(held)
        self.drop_log.append(DropRecord(
            block=held, target=target, believed=self._believed[held].position,
            gripper=gripper, released=released, landed=landed,
            pick_problem=self.pick_problem(held),
        ))
        message = f"the {held} was dropped during transport to the {target} and {self._lies(held)}"
        return StepOutcome(success=self._holds(held, target), message=message, fault="drop")

    def _lies(self, block: str) -> str:
        """Where a dropped block ended up, in words."""
        if self.position(block)[2] < TABLE_TOP - 0.01:
            return "fell off the table"
        where = self.symbolic_state().supports.get(block, TABLE)
        if where == TABLE:
            return "lies on the table"
        return f"landed {'in' if kind_of(where) == 'bowl' else 'on'} the {where}"

    # -- physics and checks ------------------------------------------------
    def _settle(self) -> None:
        """Step until every object is at rest (bounded)."""
        scene = self._require_scene()
        arm = self._require_arm()
        bodies = [scene.bodies[name] for name in self._require().objects if kind_of(name) == "block"]
        for _ in range(0, SETTLE_MAX_STEPS, SETTLE_CHECK_EVERY):
            arm.step(SETTLE_CHECK_EVERY)
            moving = False
            for body in bodies:
                lin, ang = pb.getBaseVelocity(body, physicsClientId=scene.client)
                if max(map(abs, lin)) > SETTLE_LINEAR or max(map(abs, ang)) > SETTLE_ANGULAR:
                    moving = True
                    break
            if not moving:
                return

    def _holds(self, obj: str, support: str) -> bool:
        if self.held == obj:
            return False
        return checker.on_top(self.position(obj), self.position(support), kind_of(support))

    def _all_goals_hold(self) -> bool:
        return all(s.satisfied for s in self.goal_status())

    # -- hints -------------------------------------------------------------
    @staticmethod
    def _moves_to_plan(moves: list[Move]) -> list[Action]:
        """Each move as locate, pick, locate, place: every pose is located right before it is used."""
        actions: list[Action] = []
        for move in moves:
            if not move.already_held:
                actions += [Action.of("locate", move.obj), Action.of("pick", move.obj)]
            actions += [Action.of("locate", move.target), Action.of("place", move.target)]
        actions.append(Action.of("done"))
        return actions

    def _facts(self, state: SymbolicState) -> tuple[str, ...]:
        facts = [f"the gripper holds the {state.held}" if state.held else "the gripper is empty"]
        for block, support in state.supports.items():
            if support == TABLE:
                facts.append(f"the {block} is on the table")
            elif kind_of(support) == "bowl":
                facts.append(f"the {block} is in the {support}")
            else:
                facts.append(f"the {block} is on the {support}")
        for name in self._require().objects:
            if math.dist(self._believed[name].position, self.position(name)) > STALE_DISTANCE:
                facts.append(f"the {name} has moved since it was last located")
        return tuple(facts)
