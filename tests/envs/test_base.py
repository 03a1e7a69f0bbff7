"""The rules ``EnvironmentBase`` gives every adapter: the reset guard and ``done()``."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import EnvironmentBase, GoalStatus, StepOutcome, Task
from lera_flow.errors import SimulationError


class _Lamp(EnvironmentBase):
    name = "lamp"

    def _reset(self, task_id: int, run: int) -> Task:
        self.on = False
        return Task(task_id=task_id, instruction="switch the lamp on", objects=("lamp",),
                    plan=Plan.of([Action.of("switchon", "lamp"), Action.of("done")]), goals=("lamp is on",))

    def _execute(self, action: Action) -> StepOutcome:
        self.on = self.on or action.name == "switchon"
        return StepOutcome(success=True)

    def goal_status(self) -> tuple[GoalStatus, ...]:
        self.current_task()
        return (GoalStatus(goal="lamp is on", satisfied=self.on),)


def test_every_call_before_reset_is_a_simulation_error_naming_the_environment() -> None:
    lamp = _Lamp()
    with pytest.raises(SimulationError, match=r"call reset\(task_id, run\) before using the lamp environment"):
        lamp.execute(Action.of("switchon", "lamp"))
    with pytest.raises(SimulationError):
        lamp.goal_status()


def test_done_succeeds_exactly_when_every_goal_holds() -> None:
    lamp = _Lamp()
    lamp.reset(1, 0)
    early = lamp.execute(Action.of("done"))
    assert not early.success and early.message == "goal not reached: not (lamp is on)"
    lamp.execute(Action.of("switchon", "lamp"))
    assert lamp.execute(Action.of("done")).success
    assert not lamp.execute(Action.of("done", "lamp")).success  # done() takes no argument


@pytest.mark.parametrize("env_name", ["tabletop", "virtualhome"])
def test_the_builtin_environments_keep_the_shared_rules(env_name: str) -> None:
    from lera_flow.envs import make_env

    env = make_env(env_name)
    try:
        assert isinstance(env, EnvironmentBase)
        with pytest.raises(SimulationError, match="call reset"):
            env.execute(Action.of("done"))
        task = env.reset(env.tasks()[0].task_id, 0)
        done = env.execute(Action.of("done"))  # nothing done yet: goals unmet
        assert not done.success and done.message.startswith("goal not reached: not (")
        assert all(f"not ({goal.goal})" in done.message for goal in env.goal_status() if not goal.satisfied)
        assert task.goals
    finally:
        env.close()
