"""A toy environment in its own distribution: one block, one bowl, a drop on the first place.

It uses only lera-flow's public environment protocol, its ``EnvironmentBase``
(the reset guard, and ``done()`` as "every goal holds") and entry type, as a
third-party simulator adapter would, and the shipped tabletop action schema.
"""

from __future__ import annotations

from typing import Sequence

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import EnvironmentBase, EnvOptions, GoalStatus, Observation, StepOutcome, Task
from lera_flow.envs.entry import EnvironmentEntry
from lera_flow.messages import ReferenceHints

BLOCK, BOWL = "toy block", "toy bowl"
PLAN = Plan.of([Action.of("locate", BLOCK), Action.of("pick", BLOCK), Action.of("locate", BOWL),
                Action.of("place", BOWL), Action.of("done")])


class ToyOptions(EnvOptions):
    """No options."""


class ToyEnv(EnvironmentBase):
    name = "toy"

    def __init__(self, options: ToyOptions | None = None) -> None:
        self.reset(1, 0)

    def tasks(self) -> Sequence[Task]:
        return (Task(task_id=1, instruction="put the toy block in the toy bowl", objects=(BLOCK, BOWL),
                     plan=PLAN, goals=(f"{BLOCK} on {BOWL}",), family="toy"),)

    def _reset(self, task_id: int, run: int) -> Task:
        self.holding: str | None = None
        self.placed = False
        self.places = 0
        return self.tasks()[0]

    def _execute(self, action: Action) -> StepOutcome:
        if action.name == "pick":
            self.holding = action.args[0]
        elif action.name == "place":
            self.places += 1
            if self.places == 1:  # the first place always drops
                self.holding = None
                return StepOutcome(success=False, message="the block fell")
            self.placed = self.holding == BLOCK
            self.holding = None
            return StepOutcome(success=self.placed)
        return StepOutcome(success=True)

    def goal_status(self) -> tuple[GoalStatus, ...]:
        return (GoalStatus(goal=f"{BLOCK} on {BOWL}", satisfied=self.placed),)

    def observe(self, *, image: bool) -> Observation:
        return Observation(text="the block is in the bowl" if self.placed else "the block is on the table")

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        return ReferenceHints(plan=tuple(f"{a.name}({', '.join(repr(x) for x in a.args)})" for a in PLAN),
                              facts=("the toy block lies on the table",), failure="the block fell")

    def close(self) -> None:
        pass


ENTRY = EnvironmentEntry(
    name="toy", description="a toy room from another distribution", factory="lera_flow_toy_env:ToyEnv",
    options=ToyOptions, action_schema="tabletop", runs_per_task=2,
    task_ids=lambda options: [1],
)
