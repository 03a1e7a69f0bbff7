"""Episode records: what happened in one scenario, as versioned plain JSON.

One ``EpisodeRecord`` per (pipeline, model, task, run) becomes one line of a run's
``episodes.jsonl``. Records are values: they hold no environment, router or
image bytes (frames are referenced by sha256; the PNGs live next to the run).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import GoalStatus
from lera_flow.pipeline.result import ReplanResult

RECORD_VERSION = 1
"""Bump when a field changes meaning; readers accept every version they know."""

FailureCategory = Literal[
    "goal_not_reached", "invalid_plan", "provider_error", "budget_exceeded", "replan_limit",
    "env_error", "refusal", "blocked", "empty",
]
"""Why an episode failed. ``None`` in a record means it succeeded. ``env_error``: the
environment failed, timed out or went away (``SimulationError``); ``--resume`` runs
such an episode again. ``refusal``, ``blocked``, ``empty``: a replan got no answer (the
model declined, the provider's filter blocked it, or it was empty), at whichever stage.
Every category in ``NOT_TASK_RESULTS`` is left out of Table I and run again by ``--resume``."""

NOT_TASK_RESULTS = frozenset({"provider_error", "budget_exceeded", "env_error"})
"""Failures that say nothing about the agent (a provider error, a spent budget, the
environment gone): Table I leaves such episodes out, the summary says they are missing,
and ``--resume`` runs them again."""

EndReason = Literal[
    "done", "plan_exhausted", "invalid_plan", "provider_error", "budget_exceeded", "replan_limit",
    "oracle_stopped", "env_error", "refusal", "blocked", "empty",
]
"""What stopped the action loop (independent of whether the goals hold)."""

EpisodeKey = tuple[str, str, int, int]
"""(pipeline, model, task, run): identifies an episode within a run."""


class StepRecord(BaseModel):
    """One executed action: its true outcome, what the environment reported, what the checker said."""

    model_config = ConfigDict(frozen=True)

    index: int
    """0-based position in the episode (over all plans)."""
    plan_index: int
    """0 for the initial plan, k for the plan produced by the k-th replan."""
    action: Action
    true_success: bool
    """What really happened (a pick that grasped nothing is False here)."""
    reported_success: bool | None = None
    """What the environment's failure detector reported (the official tabletop rules call
    every pick a success); None in records from before it was kept (then: ``true_success``)."""
    checker_success: bool
    """What the agent acted on: the reported verdict, unless the imperfect checker flipped it."""
    fault: str = ""
    """The environment's injected failure that struck this action (tabletop: ``drop``)."""
    message: str = ""
    skipped: bool = False
    """The Oracle agent moved past this failed action."""
    frame_sha256: str | None = None
    """The frame rendered after this step (only when a model saw it or frames were saved)."""


class ReplanRecord(BaseModel):
    """One call of the replanning pipeline and what it changed."""

    model_config = ConfigDict(frozen=True)

    index: int
    """1-based replan number within the episode."""
    step: int
    """Index of the step whose failure triggered it."""
    failed_action: Action
    frame_sha256: str | None = None
    frames_sha256: tuple[str, ...] = ()
    """The frame history the pipeline was shown (``input.images``), oldest first."""
    observation: str = ""
    """The environment's text observation handed to the pipeline (VirtualHome's graph view)."""
    old_plan: Plan
    """The remaining plan that was handed in (failed action first)."""
    new_plan: Plan | None = None
    result: ReplanResult
    latency_s: float = 0.0


class EpisodeRecord(BaseModel):
    """Everything recorded about one episode."""

    model_config = ConfigDict(frozen=True)

    version: int = RECORD_VERSION
    env: str
    env_options: dict[str, Any] = {}
    task: int
    family: str = ""
    """The task's group for per-task tables (``Task.family``; empty: the task id)."""
    run: int
    seed: int
    pipeline: str
    """Pipeline name as requested; ``none`` is the Oracle agent."""
    model: str
    settings: dict[str, Any] = {}
    """Agent options that shaped the episode (``AgentOptions``, with the Oracle policy
    resolved) and the pipeline overrides."""
    instruction: str
    initial_plan: Plan
    initial_frame_sha256: str | None = None
    steps: tuple[StepRecord, ...] = ()
    replans: tuple[ReplanRecord, ...] = ()
    goals: tuple[GoalStatus, ...] = ()
    goals_satisfied: int
    goals_total: int
    success: bool
    """All goal pairs hold at the end."""
    end_reason: EndReason
    failure: FailureCategory | None = None
    failure_message: str = ""
    wall_time_s: float = 0.0

    @property
    def key(self) -> EpisodeKey:
        return (self.pipeline, self.model, self.task, self.run)

    @property
    def n_replans(self) -> int:
        return len(self.replans)

    @property
    def replans_resolved(self) -> int:
        """Replanning attempts that resolved their failure (the paper's SRep counts these).

        An attempt resolves its failure when it returned a valid plan and that plan
        then either ran to the end of a successful episode, or was stopped only by
        something that is not the plan's fault: an injected failure (a drop) or an
        imperfect-checker flip.
        """
        resolved = 0
        for replan in self.replans:
            if replan.new_plan is None:
                continue
            steps = [s for s in self.steps if s.plan_index == replan.index]
            last = steps[-1] if steps else None
            if last is None or last.checker_success:
                resolved += self.success
                continue
            reported = last.true_success if last.reported_success is None else last.reported_success
            resolved += bool(last.fault) or last.checker_success != reported
        return resolved

    @property
    def group(self) -> str:
        """What per-task tables and the macro-average group by."""
        return self.family or str(self.task)

    @property
    def gcr(self) -> float:
        """Share of goal pairs satisfied, in percent."""
        return 100.0 * self.goals_satisfied / self.goals_total if self.goals_total else 0.0
