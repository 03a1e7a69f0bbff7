"""A tiny symbolic environment implementing the ``Environment`` protocol.

Blocks and bowls without physics: ``place`` drops the held object on chosen
place calls (seeded like the tabletop protocol, or given explicitly), ``done``
checks the goal pairs. Fast enough for unit and property tests of the agent
loop and the evaluation harness; the real PyBullet scene is tested elsewhere.
"""

from __future__ import annotations

import io
from typing import Sequence

import numpy as np
from PIL import Image as PILImage

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import EnvOptions, GoalStatus, Observation, StepOutcome, Task
from lera_flow.envs.entry import EnvironmentEntry
from lera_flow.messages import Image, ReferenceHints

# task id -> (instruction, objects, goal pairs in build order)
TASKS: dict[int, tuple[str, tuple[str, ...], tuple[tuple[str, str], ...]]] = {
    1: ("put the cyan block in the red bowl", ("cyan block", "gray block", "red bowl"),
        (("cyan block", "red bowl"),)),
    2: ("put the blocks in the bowls of the same color",
        ("blue block", "red block", "blue bowl", "red bowl"),
        (("blue block", "blue bowl"), ("red block", "red bowl"))),
    3: ("stack the blocks in the red bowl", ("blue block", "red block", "green block", "red bowl"),
        (("blue block", "red bowl"), ("red block", "blue block"), ("green block", "red block"))),
}


def pairs_plan(pairs: Sequence[tuple[str, str]]) -> Plan:
    actions: list[Action] = []
    for obj, support in pairs:
        actions += [Action.of("locate", obj), Action.of("pick", obj),
                    Action.of("locate", support), Action.of("place", support)]
    return Plan(actions=tuple(actions + [Action.of("done")]))


class FakeEnv:
    """Symbolic blocks world. ``drops``: place-call indices that drop, per (task, run);
    by default each of the first ``drop_places`` places drops with ``drop_probability``."""

    name = "fake"

    def __init__(
        self,
        drops: dict[tuple[int, int], set[int]] | None = None,
        drop_probability: float = 0.5,
        drop_places: int = 3,
    ) -> None:
        self._drops_override = drops
        self.drop_probability = drop_probability
        self.drop_places = drop_places
        self.observed_images = 0
        self.hint_calls = 0
        self.reset(1, 0)

    def tasks(self) -> Sequence[Task]:
        return [self._task(t) for t in TASKS]

    def _task(self, task_id: int) -> Task:
        instruction, objects, pairs = TASKS[task_id]
        return Task(task_id=task_id, instruction=instruction, objects=objects,
                    plan=pairs_plan(pairs), goals=tuple(f"{o} on {s}" for o, s in pairs),
                    family=str(task_id))

    def reset(self, task_id: int, run: int) -> Task:
        self.task_id, self.run = task_id, run
        self.pairs = TASKS[task_id][2]
        self.objects = TASKS[task_id][1]
        self.on: dict[str, str] = {o: "table" for o in self.objects if o.endswith("block")}
        self.holding: str | None = None
        self.located: set[str] = set()
        self.place_calls = 0
        if self._drops_override is not None:
            self.drops = set(self._drops_override.get((task_id, run), set()))
        else:
            rng = np.random.default_rng(100 * task_id + run)
            self.drops = {k for k in range(self.drop_places) if rng.random() < self.drop_probability}
        task = self._task(task_id)
        return task.model_copy(update={"info": {"seed": 100 * task_id + run}})

    def execute(self, action: Action) -> StepOutcome:
        name, args = action.name, action.args
        if name == "locate":
            if args[0] not in self.objects:
                return StepOutcome(success=False, message=f"no {args[0]} here")
            self.located.add(args[0])
            return StepOutcome(success=True)
        if name == "pick":
            if self.holding is not None or args[0] not in self.on:
                return StepOutcome(success=False, message="cannot pick")
            self.holding = args[0]
            self.on[args[0]] = "gripper"
            return StepOutcome(success=True)
        if name == "place":
            if self.holding is None:
                return StepOutcome(success=False, message="gripper is empty")
            held, self.holding = self.holding, None
            call, self.place_calls = self.place_calls, self.place_calls + 1
            if call in self.drops:
                self.on[held] = "table"
                return StepOutcome(success=False, message=f"{held} dropped")
            self.on[held] = args[0]
            return StepOutcome(success=True)
        if name == "done":
            ok = all(g.satisfied for g in self.goal_status())
            return StepOutcome(success=ok, message="" if ok else "goals not reached")
        return StepOutcome(success=False, message=f"unknown action {name}")

    def _holds(self, obj: str, support: str) -> bool:
        return self.on.get(obj) == support

    def goal_status(self) -> tuple[GoalStatus, ...]:
        return tuple(GoalStatus(goal=f"{o} on {s}", satisfied=self._holds(o, s)) for o, s in self.pairs)

    def observe(self, *, image: bool) -> Observation:
        text = "; ".join(f"{o} on {s}" for o, s in sorted(self.on.items()))
        if not image:
            return Observation(text=text)
        self.observed_images += 1
        level = (sum(ord(c) for c in text) * 7) % 256
        buf = io.BytesIO()
        PILImage.new("RGB", (24, 24), (level, 255 - level, 128)).save(buf, format="PNG")
        return Observation(text=text, image=Image(png=buf.getvalue()))

    def correct_plan(self) -> Plan:
        todo: list[tuple[str, str]] = []
        broken = False
        for obj, support in self.pairs:  # once a pair is broken, everything above is redone
            broken = broken or not self._holds(obj, support)
            if broken:
                todo.append((obj, support))
        return pairs_plan(todo)

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        self.hint_calls += 1
        return ReferenceHints(plan=tuple(str(a) for a in self.correct_plan()),
                              failure=f"{failed_action} failed")

    def info(self) -> None:
        """Its traits are its entry's (``ENTRY`` below)."""
        return None

    def supplied_action_schema(self) -> None:
        """Its plans use the schema its entry names."""
        return None

    def close(self) -> None:
        pass


class FakeOptions(EnvOptions):
    """No options: tests build ``FakeEnv`` directly and register the instance."""


def build_fake_env(options: FakeOptions) -> FakeEnv:
    return FakeEnv()


ENTRY = EnvironmentEntry(
    name="fake",
    description="symbolic blocks world for tests",
    factory="tests.agent.fake_env:build_fake_env",
    options=FakeOptions,
    action_schema="tabletop",
    runs_per_task=10,
)
