"""``TabletopEnv``: the LERa PyBullet tabletop experiment behind the ``Environment`` protocol.

The adapter: it resets scenarios (the official layout, camera, frame noise and
home pose by default), dispatches ``locate``/``pick``/``place``/``done`` (the
friction grasp by default, ``grasp=assisted`` the rigid one) and reports each step's true outcome beside the official detector's verdict
(``detection``), renders frames on demand and hands out privileged hints
(``hints``). The scenario's state is a ``world.World``; the motions are
``motions``, the injected drops ``drops``. Reset rebuilds the world in the
environment's one physics client (``resetSimulation``, ~30 ms): PyBullet's
broadphase keeps a pair cache and a clean-up cursor that ``restoreState``
does not reset, and their history changes contact-solver results in the last
bits, which a drop's tumble amplifies. Rebuilt, a scenario's outcome never
depends on what ran before it in the process.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import EnvironmentBase, GoalStatus, Observation, StepOutcome, Task
from lera_flow.envs.tabletop import hints, motions
from lera_flow.envs.tabletop.camera import OFFICIAL_CAMERA, CameraSpec, add_noise, encode_png, render_rgb
from lera_flow.envs.tabletop.detection import OfficialDetector
from lera_flow.envs.tabletop.drops import DropRecord, Drops
from lera_flow.envs.tabletop.layout import WORKSPACES, sample_start_poses
from lera_flow.envs.tabletop.lowpoly import lowpoly_urdf
from lera_flow.envs.tabletop.options import TabletopOptions
from lera_flow.envs.tabletop.planner import SymbolicState
from lera_flow.envs.tabletop.robot import HOMES, InverseKinematics, shared_ik
from lera_flow.envs.tabletop.scene import ROBOT_URDF
from lera_flow.envs.tabletop.tasks import TASK_SPECS, tasks_worded
from lera_flow.envs.tabletop.world import BelievedPose, Position, World, build_scene_and_arm, put
from lera_flow.errors import SimulationError, UsageError
from lera_flow.messages import Image, ReferenceHints

__all__ = ["BelievedPose", "DropRecord", "TabletopEnv", "scenario_seed"]

START_SETTLE_STEPS = 4
STREAMS = {"poses": 0, "drops": 1, "render": 2}
"""Independent random streams per scenario: ``default_rng([seed, stream])``. A frame's noise is
drawn afresh from ``default_rng([seed, STREAMS["render"], actions executed so far])``: a frame
depends only on the scenario and the actions, not on which frames were taken before it, nor on
a lease that reset the environment and replayed the actions (``agent.lease``)."""


def scenario_seed(task_id: int, run: int) -> int:
    return 100 * task_id + run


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
            from lera_flow.option_assignments import validate_options

            base = options.model_dump() if options is not None else {}
            options = validate_options({**base, **values}, TabletopOptions, flag="--env-opt",
                                       owner="environment 'tabletop'")
        self.options = options
        self.drops = options.drops
        self.drop_probability = options.drop_probability
        self.drop_places = options.drop_places
        self.render_noise = options.render_noise
        self.camera = camera or (OFFICIAL_CAMERA if options.layout == "official" else CameraSpec())
        self.home_point = HOMES[options.home]
        self.lowpoly_robot = options.lowpoly_robot
        self._ik: InverseKinematics | None = None
        self._home: tuple[float, ...] = ()
        self._world: World | None = None
        self._probe = motions.shared_probe()
        """Where the friction grasp's pick probe runs (the process's second physics client)."""
        self._drops = Drops(options, self._probe)
        self._detector = OfficialDetector()
        self._last: tuple[Action, StepOutcome] | None = None
        self._rng: dict[str, np.random.Generator] = {}
        self._seed = 0
        self._executed = 0
        """Actions executed since the reset (what a frame's noise is drawn from, with the seed)."""

    # -- protocol ----------------------------------------------------------
    def tasks(self) -> Sequence[Task]:
        return tasks_worded(self.options.task_text)

    def _reset(self, task_id: int, run: int) -> Task:
        if task_id not in TASK_SPECS:
            raise UsageError(f"unknown tabletop task {task_id} (tasks are 1..{len(TASK_SPECS)})")
        if run < 0:
            raise UsageError(f"run must be >= 0 (got {run})")
        spec = TASK_SPECS[task_id]
        robot_urdf = lowpoly_urdf() if self.lowpoly_robot else ROBOT_URDF
        if self._ik is None:
            self._ik = shared_ik(robot_urdf)
            self._home = tuple(self._ik.solve(self.home_point, 0.0, seed=[0.0] * 6))
        client = self._world.scene.client if self._world is not None else None
        scene, arm = build_scene_and_arm(spec, robot_urdf, self._ik, self._home, client, self.options.grasp)
        seed = scenario_seed(task_id, run)
        self._rng = {name: np.random.default_rng([seed, STREAMS[name]]) for name in ("poses", "drops")}
        self._seed, self._executed = seed, 0
        poses = sample_start_poses(spec.objects, self._rng["poses"], WORKSPACES[self.options.layout])
        for name in spec.objects:
            put(scene, name, poses[name])
        arm.step(START_SETTLE_STEPS)
        arm.steps = 0
        self._world = world = World(scene=scene, arm=arm, spec=spec, options=self.options, robot_urdf=robot_urdf)
        self._drops.reset(self._rng["drops"])
        world.locate_all()  # the official runner locates every object when the episode starts
        self._detector.reset()
        self._last = None
        task = tasks_worded(self.options.task_text)[task_id - 1]
        return task.model_copy(update={"info": {"seed": seed, "run": run}})

    def execute(self, action: Action) -> StepOutcome:
        world = self._require()
        self._executed += 1
        known = False
        if action.name == self.done_action:
            known = not action.args
            outcome = self.done_outcome(action)
        elif action.name not in ("locate", "pick", "place"):
            outcome = motions.fail(f"unknown action {action.name!r} (tabletop actions: locate, pick, place, done)")
        elif len(action.args) != 1:
            if action.name == "place":
                self._count_place()
            outcome = motions.fail(f"{action.name} takes one object (got {action})")
        elif action.args[0] not in world.spec.objects:
            if action.name == "place":
                self._count_place()
            objects = ", ".join(world.spec.objects)
            outcome = motions.fail(f"there is no {action.args[0]!r} in this scene (objects: {objects})")
        else:
            known = True
            outcome = self._act(world, action.name, action.args[0])
        if known and self.options.detection == "official":
            reported = self._detector.report(action, on_top=world.holds, goals_hold=world.goals_hold)
            if reported != outcome.success:
                outcome = outcome.model_copy(update={"reported": reported})
        self._last = (action, outcome)
        return outcome

    def goal_status(self) -> tuple[GoalStatus, ...]:
        return self._require().goal_status()

    def observe(self, *, image: bool) -> Observation:
        held = self._require().held
        text = f"gripper: holding the {held}" if held else "gripper: empty"
        return Observation(text=text, image=self.render() if image else None)

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        return hints.reference_hints(self._require(), failed_action, self._last, remaining_plan)

    def close(self) -> None:
        if self._world is not None:
            self._world.scene.close()
        self._ik = None  # the process's solver (robot.shared_ik) and pick probe stay for the next environment
        self._world = None

    # -- public extras (tests, benchmark, docs) -----------------------------
    def render(self) -> Image:
        world = self._require()
        rgb = render_rgb(world.scene.client, self.camera)
        noise = np.random.default_rng([self._seed, STREAMS["render"], self._executed])
        rgb = add_noise(rgb, self.render_noise, noise)
        return encode_png(rgb)

    def position(self, name: str) -> Position:
        return self._require().position(name)

    def positions(self) -> dict[str, Position]:
        return self._require().positions()

    def believed(self, name: str) -> BelievedPose:
        """Where pick and place would go for ``name``: its pose when last located."""
        return self._require().believed[name]

    @property
    def held(self) -> str | None:
        return self._require().held

    @property
    def physics_steps(self) -> int:
        return self._require().arm.steps

    @property
    def place_calls(self) -> int:
        """Place calls of the current scenario (each of the first ``drop_places`` may drop)."""
        return self._drops.place_calls

    @property
    def drop_count(self) -> int:
        return self._drops.count

    @property
    def drop_log(self) -> list[DropRecord]:
        """Every drop of the current scenario, in order."""
        return self._drops.log

    def pick_problem(self, name: str) -> str:
        """Why a pick of the block ``name`` at its true pose would not hold it; empty if it would."""
        return motions.pick_problem(self._require(), name, self._probe)

    def symbolic_state(self) -> SymbolicState:
        """What rests on what, read from the true poses."""
        return self._require().symbolic_state()

    # -- actions -----------------------------------------------------------
    def _require(self) -> World:
        if self._world is None:
            raise SimulationError("call reset(task_id, run) before using the tabletop environment")
        return self._world

    def _count_place(self) -> bool:
        """Count a place call; True when this call drops the held object."""
        return self._drops.count_place(drops=self.drops, places=self.drop_places, probability=self.drop_probability)

    def _act(self, world: World, name: str, obj: str) -> StepOutcome:
        """``locate``, ``pick`` or ``place`` of a known object: its true outcome."""
        if name == "locate":
            return motions.locate(world, obj)
        if name == "pick":
            return motions.pick(world, obj, self._probe)
        drop = self._count_place()  # every place call counts, even one that fails below
        carry = motions.prepare_place(world, obj)
        if isinstance(carry, StepOutcome):
            return carry
        return self._drops.drop(world, carry) if drop else motions.place(world, carry)
