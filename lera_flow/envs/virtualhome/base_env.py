"""What every VirtualHome environment shares: reset, execute with the checked executor, done().

``VirtualHomeBase`` implements the protocol steps that do not depend on where
tasks come from: one run per task, stepping through ``CheckedExecutor``,
``done()`` as a goal check, and the names of the steps that succeeded (for
required-action goals). Subclasses say which tasks exist, how a task's start
state is built and how its goals, observations and hints are computed.
"""

from __future__ import annotations

from typing import Any

from lera_flow.envs.base import GoalStatus, StepOutcome, Task
from lera_flow.envs.virtualhome.executor import CheckedExecutor
from lera_flow.envs.virtualhome.state_view import StateView
from lera_flow.errors import SimulationError, UsageError
from lera_flow.schemas.plan import Action
from lera_flow.schemas.predicates import Fact


class VirtualHomeBase:
    """The shared part of the VirtualHome environments (see the module docstring)."""

    name = "virtualhome"
    action_schema = "virtualhome"
    runs_per_task = 1
    text_observations = True
    """Models see the text view of the graph: there is no camera, only a schematic."""
    suite_label = "VirtualHome"
    """How messages name the suite ("unknown VirtualHome-ChaOS episode 7")."""

    def __init__(self) -> None:
        self._executor = CheckedExecutor()
        self._state: Any = None
        self._current: Task | None = None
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

    def reset(self, task_id: int, run: int) -> Task:
        if run != 0:
            raise UsageError(f"{self.suite_label} has one run per episode (run 0), got run {run}; use --runs 1")
        task = self._task(task_id)
        if task is None:
            raise UsageError(f"unknown {self.suite_label} episode {task_id} (episodes 1..{self._task_count()})")
        self._state = self._start_state(task_id)
        self._current = task
        self._executed = []
        self._last_message = ""
        return task

    def execute(self, action: Action) -> StepOutcome:
        self._require_task()
        if action.name.lower() == "done":
            unmet = [g.goal for g in self.goal_status() if not g.satisfied]
            outcome = StepOutcome(
                success=not unmet, message="all goals hold" if not unmet else f"unmet: {'; '.join(unmet)}"
            )
        else:
            outcome, self._state = self._executor.step(self._state, action)
        if outcome.success:
            self._executed.append(action.name)
        else:
            self._last_message = outcome.message
        return outcome

    def goal_status(self) -> tuple[GoalStatus, ...]:
        self._require_task()
        return self._goal_checks(self._view())

    def close(self) -> None:
        self._state = None
        self._current = None

    def graph_dict(self) -> dict[str, Any]:
        """The current state as VirtualHome writes a graph (``nodes``, ``edges``)."""
        self._require_task()
        return self._state.to_dict()

    def symbolic_facts(self) -> frozenset[Fact]:
        """The current state as the action schema's facts, for ``validate_plan(..., facts=...)``."""
        from lera_flow.envs.virtualhome.facts import graph_facts

        self._require_task()
        return graph_facts(self._state, self._character_id())

    # -- helpers ---------------------------------------------------------------------

    def _view(self) -> StateView:
        return StateView(self._state, self._character_id())

    def _require_task(self) -> Task:
        if self._current is None:
            raise SimulationError("call reset(task_id, run) before using the VirtualHome environment")
        return self._current

    def _failure_text(self, failed_action: Action | None) -> str:
        if failed_action is None:
            return ""
        return f"{failed_action} failed: {self._last_message}" if self._last_message else f"{failed_action} failed"
