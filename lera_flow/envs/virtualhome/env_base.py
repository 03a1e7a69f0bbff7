"""What every VirtualHome environment shares: reset, execute with the checked executor, done().

``VirtualHomeBase`` implements the protocol steps that do not depend on where
tasks come from: one run per task, stepping through ``CheckedExecutor``,
``done()`` as a goal check (``EnvironmentBase``), and the names of the steps that succeeded (for
required-action goals). Subclasses say which tasks exist, how a task's start
state is built and how its goals, observations and hints are computed.
"""

from __future__ import annotations

from typing import Any

from lera_flow.action_schemas.plan import Action
from lera_flow.action_schemas.predicates import Fact
from lera_flow.envs.base import EnvironmentBase, GoalStatus, StepOutcome, Task
from lera_flow.envs.virtualhome.executor import CheckedExecutor
from lera_flow.envs.virtualhome.state_view import StateView
from lera_flow.errors import UsageError


class VirtualHomeBase(EnvironmentBase):
    """The shared part of the VirtualHome environments (see the module docstring)."""

    name = "virtualhome"
    suite_label = "VirtualHome"
    """How messages name the suite ("unknown VirtualHome-ChaOS episode 7")."""

    def __init__(self) -> None:
        self._executor = CheckedExecutor()
        self._state: Any = None
        self._executed: list[str] = []
        self._last_message = ""

    # -- what subclasses provide ---------------------------------------------------

    def _task(self, task_id: int) -> Task | None:
        raise NotImplementedError

    def _start_state(self, task_id: int) -> Any:
        raise NotImplementedError

    def _character_id(self) -> int:
        raise NotImplementedError

    def _goal_checks(self, view: StateView) -> tuple[GoalStatus, ...]:
        raise NotImplementedError

    def _task_count(self) -> int:
        raise NotImplementedError

    # -- protocol ------------------------------------------------------------------

    def _reset(self, task_id: int, run: int) -> Task:
        if run != 0:
            raise UsageError(f"{self.suite_label} has one run per episode (run 0), got run {run}; use --runs 1")
        task = self._task(task_id)
        if task is None:
            raise UsageError(f"unknown {self.suite_label} episode {task_id} (episodes 1..{self._task_count()})")
        self._state = self._start_state(task_id)
        self._executed = []
        self._last_message = ""
        return task

    def execute(self, action: Action) -> StepOutcome:
        outcome = super().execute(action)  # done() and the reset guard: the shared rules
        if outcome.success:
            self._executed.append(action.name)
        else:
            self._last_message = outcome.message
        return outcome

    def _execute(self, action: Action) -> StepOutcome:
        outcome, self._state = self._executor.step(self._state, action)
        return outcome

    def goal_status(self) -> tuple[GoalStatus, ...]:
        self.current_task()
        return self._goal_checks(self._view())

    def close(self) -> None:
        self._state = None
        self.forget_task()

    def graph_dict(self) -> dict[str, Any]:
        """The current state as VirtualHome writes a graph (``nodes``, ``edges``)."""
        self.current_task()
        return self._state.to_dict()

    def symbolic_facts(self) -> frozenset[Fact]:
        """The current state as the action schema's facts, for ``validate_plan(..., facts=...)``."""
        from lera_flow.envs.virtualhome.facts import graph_facts

        self.current_task()
        return graph_facts(self._state, self._character_id())

    # -- helpers ---------------------------------------------------------------------

    def _view(self) -> StateView:
        return StateView(self._state, self._character_id())

    def _failure_text(self, failed_action: Action | None) -> str:
        if failed_action is None:
            return ""
        return f"{failed_action} failed: {self._last_message}" if self._last_message else f"{failed_action} failed"
