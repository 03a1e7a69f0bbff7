"""The environment protocol every simulator adapter implements.

An environment owns its tasks, resets to a scenario (task, run), executes one
plan action and reports its *true* outcome (and, where the environment's own
detector reports something else, that verdict too), evaluates goal conditions, renders
observations on demand and produces privileged ``ReferenceHints`` for the
``reference`` provider. The agent loop (``lera_flow.agent``) only talks to this
protocol; checker noise (verdict flips) is the agent's job, not the env's.
``EnvironmentBase`` holds the rules every adapter shares (the reset guard, and
``done()`` as "every goal holds"); adapters inherit it, the protocol does not
require it. ``EnvTraits`` is what an environment is like (its action schema, runs
per task, ...): its entry says it, and an instance refines it only through ``info()``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal, Protocol, Sequence, runtime_checkable

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.errors import SimulationError
from lera_flow.messages import Image, ReferenceHints

if TYPE_CHECKING:
    from lera_flow.action_schemas.action_schema import ActionSchema


class EnvOptions(BaseModel):
    """Base of every environment's options model (``--env-opt KEY=VALUE``).

    Each environment subclasses it with typed, documented fields; the values a
    run used are recorded in ``run.json`` and in every episode record.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")


OraclePolicy = Literal["stop", "skip"]


class EnvTraits(BaseModel):
    """What an environment is like, as the run needs to know it before and while it runs.

    ``EnvironmentEntry.traits()`` gives them for a registered environment; an instance
    whose traits are only known once built (a remote server's) answers them from
    ``info()``. The remote protocol's ``EnvInfo`` is this model plus the server's name.
    """

    model_config = ConfigDict(frozen=True)

    action_schema: str = Field(description="name of the action schema its plans are written in")
    runs_per_task: int = Field(10, ge=1, description="runs of each task a benchmark makes by default")
    text_observations: bool = Field(False, description="models are shown observe().text (no camera)")
    oracle_policy: OraclePolicy = Field(
        "skip", description="what the Oracle does after a reported failure, unless the run says otherwise")
    hints: bool = Field(False, description="POST .../hints answers (privileged state for model 'reference')")


class Task(BaseModel):
    """One task of an environment's suite."""

    model_config = ConfigDict(frozen=True)

    task_id: int
    instruction: str
    objects: tuple[str, ...]
    """The object vocabulary the plan parser accepts for this task."""
    plan: Plan
    """Ground-truth plan; succeeds when nothing goes wrong."""
    goals: tuple[str, ...]
    """Goal conditions in words, e.g. ``"cyan block on red bowl"``."""
    family: str = ""
    """Group used for per-task tables (tabletop: the task number; VirtualHome: task type)."""
    info: dict[str, Any] = {}

    @property
    def vocabulary(self) -> tuple[str, ...] | dict[str, Any]:
        """What the plan parser resolves names against: ``info["vocabulary"]`` (surface
        name -> canonical names) where the environment gives one, else ``objects``."""
        return self.info.get("vocabulary") or self.objects


class StepOutcome(BaseModel):
    """The result of executing one action: the truth, and what the detector reports."""

    model_config = ConfigDict(frozen=True)

    success: bool
    """The true outcome."""
    message: str = ""
    """Why it failed (or a short note of what happened), for records and reports."""
    reported: bool | None = None
    """What the environment's failure detector reports when it differs from the truth
    (the official tabletop rules never report a pick as failed); None: the truth."""
    fault: str = ""
    """The injected failure that struck this action (tabletop: ``"drop"``), if any."""

    @property
    def detected(self) -> bool:
        """The verdict the agent's checker starts from (before any imperfect-checker flip)."""
        return self.success if self.reported is None else self.reported


class GoalStatus(BaseModel):
    model_config = ConfigDict(frozen=True)

    goal: str
    satisfied: bool


class Observation(BaseModel):
    """What a model may be shown: a text description and, if asked, an image."""

    model_config = ConfigDict(frozen=True)

    text: str = ""
    image: Image | None = None


@runtime_checkable
class Environment(Protocol):
    """An adapter around one simulator. Instances are used by one process."""

    name: str

    def info(self) -> EnvTraits | None:
        """This instance's traits when they differ from its entry's (a remote server says
        its own); None: the entry's (``EnvironmentEntry.traits``)."""
        ...

    def supplied_action_schema(self) -> ActionSchema | None:
        """The action schema this instance brings itself (a remote server sends its own,
        checked); None: the one its traits name is looked up among the schema files."""
        ...

    def tasks(self) -> Sequence[Task]: ...

    def reset(self, task_id: int, run: int) -> Task:
        """Start scenario (task_id, run); all randomness is seeded from them."""
        ...

    def execute(self, action: Action) -> StepOutcome:
        """Execute one action; never raises for an impossible action."""
        ...

    def goal_status(self) -> tuple[GoalStatus, ...]: ...

    def observe(self, *, image: bool) -> Observation:
        """Describe the current state; render an image only when ``image``."""
        ...

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        """Privileged truth for the ``reference`` provider (never shown to a VLM)."""
        ...

    def close(self) -> None: ...


class EnvironmentBase:
    """The rules every environment shares, for adapters to inherit (the protocol does not require it).

    - ``reset`` starts a scenario through the subclass's ``_reset`` and remembers its task;
      every other call before it is a ``SimulationError`` (``current_task``).
    - ``done()`` succeeds exactly when every goal holds (``done_outcome``), whatever the
      simulator: ``execute`` answers it and hands every other action to ``_execute``.

    A subclass whose ``execute`` must do more (the tabletop's failure detector) overrides
    it and calls ``current_task`` and ``done_outcome`` itself.
    """

    name: str = "environment"
    done_action: str = "done"

    _current_task: Task | None = None

    def reset(self, task_id: int, run: int) -> Task:
        self._current_task = None
        task = self._reset(task_id, run)
        self._current_task = task
        return task

    def execute(self, action: Action) -> StepOutcome:
        self.current_task()
        if action.name.lower() == self.done_action:
            return self.done_outcome(action)
        return self._execute(action)

    def current_task(self) -> Task:
        """The task of the scenario in progress; a ``SimulationError`` before ``reset``."""
        if self._current_task is None:
            raise SimulationError(f"call reset(task_id, run) before using the {self.name} environment")
        return self._current_task

    def done_outcome(self, action: Action) -> StepOutcome:
        """``done()``: a success exactly when every goal holds, the unmet goals named otherwise."""
        if action.args:
            return StepOutcome(success=False, message=f"{self.done_action}() takes no argument (got {action})")
        unmet = [status.goal for status in self.goal_status() if not status.satisfied]
        if unmet:
            return StepOutcome(success=False, message="goal not reached: " + "; ".join(f"not ({g})" for g in unmet))
        return StepOutcome(success=True, message="all goal conditions hold")

    def info(self) -> EnvTraits | None:
        """None: an adapter's traits are its entry's."""
        return None

    def supplied_action_schema(self) -> ActionSchema | None:
        """None: an adapter's plans use the schema file its entry names."""
        return None

    def forget_task(self) -> None:
        """After ``close``: the next call needs a ``reset`` again."""
        self._current_task = None

    # -- what a subclass provides ------------------------------------------------
    def _reset(self, task_id: int, run: int) -> Task:
        raise NotImplementedError

    def _execute(self, action: Action) -> StepOutcome:
        raise NotImplementedError

    def goal_status(self) -> tuple[GoalStatus, ...]:
        raise NotImplementedError
