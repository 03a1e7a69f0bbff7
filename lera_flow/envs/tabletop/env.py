"""``TabletopEnv``: the LERa PyBullet tabletop experiment behind the ``Environment`` protocol.

Executes ``locate``/``pick``/``place``/``done`` with real carrying physics,
injects the protocol's drops (each of the first ``drop_places`` place calls
drops the held object half-way with ``drop_probability``), checks verdicts
geometrically, renders frames on demand and builds privileged reference
hints. Reset: four scenes per process (tasks share object sets; unused
objects are parked), each built once and restored with ``restoreState`` after
detaching the grasp, re-homing the motors and flushing cached contacts, so a
scenario's outcome never depends on what ran before it in the process.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from lera_flow.envs.tabletop.bullet import pb

from lera_flow.envs.base import GoalStatus, Observation, StepOutcome, Task
from lera_flow.envs.tabletop import checker
from lera_flow.envs.tabletop.camera import CameraSpec, add_noise, encode_png, render_rgb
from lera_flow.envs.tabletop.layout import Pose, drop_point, sample_start_poses
from lera_flow.envs.tabletop.lowpoly import lowpoly_urdf
from lera_flow.envs.tabletop.options import TabletopOptions
from lera_flow.envs.tabletop.planner import TABLE, Move, SymbolicState, plan_moves
from lera_flow.envs.tabletop.robot import GRIPPER_CLOSED, GRIPPER_OPEN, HOME_GRASP_POINT, Arm, InverseKinematics
from lera_flow.envs.tabletop.scene import (
    BLOCK_HALF,
    BLOCK_MASS,
    BOWL_FLOOR,
    ROBOT_URDF,
    TABLE_TOP,
    Scene,
    build_scene,
    kind_of,
    parking_position,
)
from lera_flow.envs.tabletop.tasks import TASK_SPECS, TASKS, TaskSpec, scene_objects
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
SETTLE_MAX_STEPS = 160
SETTLE_CHECK_EVERY = 4
SETTLE_LINEAR = 0.01
SETTLE_ANGULAR = 0.2
START_SETTLE_STEPS = 4
STREAMS = {"poses": 0, "drops": 1, "render": 2}
"""Independent random streams per scenario: ``default_rng([seed, stream])``."""


def scenario_seed(task_id: int, run: int) -> int:
    return 100 * task_id + run


def _render_action(action: Action) -> str:
    try:
        from lera_flow.schemas.render import render_action
    except ImportError:  # the schemas package may not provide it yet
        return str(action)
    return render_action(action)


class TabletopEnv:
    """The tabletop environment; one instance per process (scenes are cached inside)."""

    name = "tabletop"
    action_schema = "tabletop"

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
        self._scenes: dict[tuple[str, ...], tuple[Scene, Arm]] = {}
        self._scene: Scene | None = None
        self._arm: Arm | None = None
        self._spec: TaskSpec | None = None
        self.place_calls = 0
        self.drop_count = 0
        self._last: tuple[Action, StepOutcome] | None = None
        self._rng: dict[str, np.random.Generator] = {}

    # -- protocol ----------------------------------------------------------
    def tasks(self) -> Sequence[Task]:
        return TASKS

    def reset(self, task_id: int, run: int) -> Task:
        if task_id not in TASK_SPECS:
            raise UsageError(f"unknown tabletop task {task_id} (tasks are 1..{len(TASK_SPECS)})")
        if run < 0:
            raise UsageError(f"run must be >= 0 (got {run})")
        spec = TASK_SPECS[task_id]
        scene, arm = self._scene_for(scene_objects(task_id))
        arm.rehome(scene.home_joints)
        self._forget_contacts(scene)
        pb.restoreState(stateId=scene.saved_state, physicsClientId=scene.client)
        seed = scenario_seed(task_id, run)
        self._rng = {name: np.random.default_rng([seed, stream]) for name, stream in STREAMS.items()}
        poses = sample_start_poses(spec.objects, self._rng["poses"])
        for index, name in enumerate(scene.bodies):
            self._put(scene, name, poses.get(name), index)
        arm.step(START_SETTLE_STEPS)
        arm.steps = 0
        self._scene, self._arm, self._spec = scene, arm, spec
        self.place_calls = 0
        self.drop_count = 0
        self._last = None
        return TASKS[task_id - 1].model_copy(update={"info": {"seed": seed, "run": run}})

    def execute(self, action: Action) -> StepOutcome:
        spec = self._require()
        handlers = {"locate": self._locate, "pick": self._pick, "place": self._place}
        if action.name == "done":
            outcome = self._done() if not action.args else self._fail(f"done() takes no argument (got {action})")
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
            outcome = handlers[action.name](action.args[0])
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
        if outcome.success:  # the agent's checker flipped a true success
            return f"{failed_action} actually succeeded ({outcome.message})"
        return outcome.message

    def close(self) -> None:
        for scene, _ in self._scenes.values():
            scene.close()
        self._scenes.clear()
        if self._ik is not None:
            self._ik.close()
            self._ik = None
        self._scene = self._arm = None

    # -- public extras (tests, benchmark, docs) -----------------------------
    def render(self) -> Image:
        scene = self._require_scene()
        rgb = render_rgb(scene.client, self.camera)
        rgb = add_noise(rgb, self.render_noise, self._rng["render"])
        return encode_png(rgb)

    def position(self, name: str) -> tuple[float, float, float]:
        scene = self._require_scene()
        pos, _ = pb.getBasePositionAndOrientation(scene.bodies[name], physicsClientId=scene.client)
        return (float(pos[0]), float(pos[1]), float(pos[2]))

    def positions(self) -> dict[str, tuple[float, float, float]]:
        return {name: self.position(name) for name in self._require().objects}

    @property
    def held(self) -> str | None:
        return self._require_arm().held

    @property
    def physics_steps(self) -> int:
        return self._require_arm().steps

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
    def _scene_for(self, objects: tuple[str, ...]) -> tuple[Scene, Arm]:
        key = objects
        if key not in self._scenes:
            robot_urdf = lowpoly_urdf() if self.lowpoly_robot else ROBOT_URDF
            if self._ik is None:
                self._ik = InverseKinematics(robot_urdf)
            scene = build_scene(key, robot_urdf)
            arm = Arm(scene, self._ik)
            home = self._ik.solve(HOME_GRASP_POINT, 0.0, seed=[0.0] * 6)
            scene.home_joints = tuple(home)
            for joint, angle in zip((1, 2, 3, 4, 5, 6), home):
                pb.resetJointState(scene.robot, joint, angle, physicsClientId=scene.client)
            arm.rehome(home)
            scene.saved_state = pb.saveState(physicsClientId=scene.client)
            self._scenes[key] = (scene, arm)
        return self._scenes[key]

    @staticmethod
    def _forget_contacts(scene: Scene) -> None:
        """Drop every cached contact pair, so the next scenario does not depend on the last one.

        ``restoreState`` restores poses and velocities but not the broadphase
        pair cache; contact warm-starting from the previous episode would make
        outcomes depend on run order. Parking every object apart and running
        collision detection once empties the cache.
        """
        for index, body in enumerate(scene.bodies.values()):
            pb.resetBasePositionAndOrientation(
                body, parking_position(index), (0.0, 0.0, 0.0, 1.0), physicsClientId=scene.client
            )
        pb.performCollisionDetection(physicsClientId=scene.client)

    @staticmethod
    def _put(scene: Scene, name: str, pose: Pose | None, index: int) -> None:
        """Put ``name`` at its start pose, or park it (static, under the table) when ``pose`` is None."""
        body, client = scene.bodies[name], scene.client
        if kind_of(name) == "block":  # same calls every reset, so history never matters
            pb.changeDynamics(body, -1, mass=BLOCK_MASS if pose is not None else 0.0, physicsClientId=client)
        if pose is None:
            position, orn = parking_position(index), (0.0, 0.0, 0.0, 1.0)
        else:
            z = TABLE_TOP + (BLOCK_HALF if kind_of(name) == "block" else 0.0)
            position, orn = (pose.x, pose.y, z), pb.getQuaternionFromEuler((0.0, 0.0, pose.yaw))
        pb.resetBasePositionAndOrientation(body, position, orn, physicsClientId=client)
        pb.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=client)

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

    # -- actions -----------------------------------------------------------
    @staticmethod
    def _fail(message: str) -> StepOutcome:
        return StepOutcome(success=False, message=message)

    def _count_place(self) -> bool:
        """Count a place call; True when this call drops the held object."""
        self.place_calls += 1
        if not self.drops or self.place_calls > self.drop_places:
            return False
        return bool(self._rng["drops"].random() < self.drop_probability)

    def _locate(self, name: str) -> StepOutcome:
        x, y, z = self.position(name)
        return StepOutcome(success=True, message=f"{name} at ({x:.3f}, {y:.3f}, {z:.3f})")

    def _reachable(self, name: str) -> str:
        """Empty when the gripper can work at ``name``; else why not."""
        x, y, z = self.position(name)
        radius = math.hypot(x, y)
        if z < TABLE_TOP - 0.01:
            return f"the {name} fell off the table"
        if not REACH[0] <= radius <= REACH[1]:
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
        """Above, down, grasp, lift. No prior ``locate`` is required here: the plan
        validator checks that symbolically; physically the true pose is always known."""
        arm = self._require_arm()
        if arm.held is not None:
            return self._fail(f"cannot pick the {name}: the gripper already holds the {arm.held}")
        if kind_of(name) != "block":
            return self._fail(f"cannot pick the {name}: only blocks can be picked")
        why = self._reachable(name)
        if why:
            return self._fail(f"cannot pick the {name}: {why}")
        covered = self._blocks_on(name)
        if covered:
            return self._fail(f"cannot pick the {name}: the {covered[0]} is on top of it")
        scene = self._require_scene()
        x, y, z = self.position(name)
        _, orn = pb.getBasePositionAndOrientation(scene.bodies[name], physicsClientId=scene.client)
        yaw = pb.getEulerFromQuaternion(orn)[2]
        yaw = (yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4
        arm.set_gripper(GRIPPER_OPEN, steps=0)
        arm.move_to((x, y, self._carry_height()), yaw)
        arm.move_to((x, y, z), yaw, stop=True)
        arm.set_gripper(GRIPPER_CLOSED)
        arm.attach(name)
        arm.move_to((x, y, self._carry_height()), yaw)
        held_at = self.position(name)
        if math.dist(held_at, arm.grasp_point()) > 0.03:
            arm.release()
            self._settle()
            return self._fail(f"the {name} slipped out of the gripper while lifting")
        return StepOutcome(success=True, message=f"holding the {name}")

    def _carry_height(self) -> float:
        """Grasp-point height for travel: clear of every block in the scene (the held one aside)."""
        held = self.held
        tops = [p[2] + BLOCK_HALF for n, p in self.positions().items() if kind_of(n) == "block" and n != held]
        return max([MIN_CARRY_HEIGHT] + [t + CARRY_CLEARANCE for t in tops])

    def _support_top(self, target: str) -> float:
        """Height of the surface a block placed on ``target`` lands on."""
        spec = self._require()
        held = self.held
        pos = self.positions()
        tx, ty, tz = pos[target]
        top = tz + (BOWL_FLOOR if kind_of(target) == "bowl" else BLOCK_HALF)
        for b in spec.objects:
            if kind_of(b) != "block" or b in (held, target):
                continue
            bx, by, bz = pos[b]
            if math.hypot(bx - tx, by - ty) < 0.05 and bz > tz:
                top = max(top, bz + BLOCK_HALF)
        return top

    def _place(self, target: str) -> StepOutcome:
        """Carry over ``target``, descend, stop, let go, return to rest; or drop half-way."""
        drop = self._count_place()  # every place call counts, even one that fails below
        arm = self._require_arm()
        held = arm.held
        if held is None:
            return self._fail(f"cannot place on the {target}: the gripper holds nothing")
        if target == held:
            return self._fail(f"cannot place the {held} on itself")
        why = self._reachable(target)
        if why:
            return self._fail(f"cannot place on the {target}: {why}")
        gx, gy, gz = arm.grasp_point()
        hx, hy, hz = self.position(held)
        gz = self._carry_height()
        tx, ty, _ = self.position(target)
        yaw = 0.0
        if drop:
            others = {n: p[:2] for n, p in self.positions().items() if n != held}
            px, py = drop_point((hx, hy), (tx, ty), others)
            arm.move_to((px + gx - hx, py + gy - hy, gz), yaw, stop=True)  # stop before letting go
            arm.release()
            arm.set_gripper(GRIPPER_OPEN, steps=0)  # the fingers open on the way
            arm.move_to(HOME_GRASP_POINT)  # back to rest: the camera sees the scene and the empty gripper
            self._settle()
            self.drop_count += 1
            where = self.symbolic_state().supports.get(held, TABLE)
            lies = "lies on the table" if where == TABLE else f"landed on the {where}"
            return self._fail(f"the {held} was dropped during transport to the {target} and {lies}")
        release = self._support_top(target) + BLOCK_HALF + RELEASE_GAP + (gz - hz)
        over = (tx + gx - hx, ty + gy - hy)
        arm.move_to((over[0], over[1], gz), yaw)
        arm.move_to((over[0], over[1], release), yaw, stop=True)
        arm.release()
        arm.set_gripper(GRIPPER_OPEN, steps=0)
        arm.move_to(HOME_GRASP_POINT)  # the fingers never touch blocks, so no lift is needed first
        self._settle()
        if self._holds(held, target):
            return StepOutcome(success=True, message=f"the {held} is on the {target}")
        return self._fail(f"the {held} did not end up on the {target}")

    def _done(self) -> StepOutcome:
        failed = [s.goal for s in self.goal_status() if not s.satisfied]
        if failed:
            return self._fail("goal not reached: " + "; ".join(f"not ({g})" for g in failed))
        return StepOutcome(success=True, message="all goal conditions hold")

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

    # -- hints -------------------------------------------------------------
    @staticmethod
    def _moves_to_plan(moves: list[Move]) -> list[Action]:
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
        return tuple(facts)
