"""One episode: the agent loop on one scenario, turned into an ``EpisodeRecord``.

``run_episode`` takes what is already built (the environment, or a lease on a
shared one, and the replanner) and what identifies the episode; it builds
nothing and keeps nothing, so any executor can call it from any thread.
Building environments, pipelines and routers once per process is the run's
``Runtime`` (``lera_flow.evaluation.runtime``).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Callable, NamedTuple

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.agent.checker import Checker
from lera_flow.agent.loop import Agent, Replanner
from lera_flow.agent.options import AgentOptions
from lera_flow.agent.records import EpisodeRecord, FailureCategory
from lera_flow.envs.base import Environment
from lera_flow.messages import Image
from lera_flow.pipeline.pipeline_spec import FrameHistory

ORACLE_PIPELINE = "none"
"""Pipeline name of the Oracle agent: no replanning (see ``AgentOptions.oracle_policy``)."""


class EpisodeIdentity(BaseModel):
    """What names an episode and shapes its record (everything but the live objects)."""

    model_config = ConfigDict(frozen=True)

    env: str
    env_options: dict[str, Any] = Field(default_factory=dict)
    pipeline: str
    """Pipeline as requested; ``none`` is the Oracle agent."""
    model: str
    task: int
    run: int
    overrides: tuple[str, ...] = ()

    @property
    def is_oracle(self) -> bool:
        return self.pipeline == ORACLE_PIPELINE


class Replanning(NamedTuple):
    """How an episode repairs its plan: the replanner (None: the Oracle) and what it reads."""

    replanner: Replanner | None
    uses_image: bool = False
    frame_history: FrameHistory | None = None
    """The pipeline's ``frames`` when a stage reads ``input.images``."""


def frame_writer(frames_dir: str | None) -> Callable[[Image], None] | None:
    """A sink that stores each frame once as ``<sha256>.png`` in ``frames_dir``."""
    if frames_dir is None:
        return None
    directory = Path(frames_dir)

    def write(image: Image) -> None:
        from lera_flow.atomic_files import storage_error, write_atomic

        target = directory / f"{image.sha256}.png"
        if target.exists():
            return
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise storage_error(exc, directory, doing="create") from None
        write_atomic(target, image.png)  # content-addressed: concurrent writers agree

    return write


def run_episode(
    identity: EpisodeIdentity,
    env: Environment,
    replanning: Replanning,
    *,
    agent: AgentOptions,
    frame_sink: Callable[[Image], None] | None = None,
    text_observations: bool = False,
) -> EpisodeRecord:
    """Run one scenario and return its record. Replan failures are recorded, not raised.

    ``agent`` must have its Oracle policy resolved (the environment's default
    filled in); ``text_observations`` is the environment's trait (models read
    ``observe().text``).
    """
    started = time.perf_counter()
    loop = Agent(
        env,
        replanner=replanning.replanner,
        checker=Checker(agent.checker_flip_p, task=identity.task, run=identity.run),
        uses_image=replanning.uses_image,
        frame_history=replanning.frame_history,
        max_replans=agent.max_replans,
        save_frames=agent.save_frames,
        frame_sink=frame_sink,
        oracle_policy=agent.oracle_policy or "skip",
        text_observations=text_observations,
    )
    out = loop.run(identity.task, identity.run)
    satisfied = sum(1 for g in out.goals if g.satisfied)
    success = bool(out.goals) and satisfied == len(out.goals)
    failure: FailureCategory | None = None
    if not success:
        reason = out.end_reason
        failure = reason if reason not in ("done", "plan_exhausted", "oracle_stopped") else "goal_not_reached"
    return EpisodeRecord(
        env=identity.env,
        env_options=identity.env_options,
        task=identity.task,
        family=out.task.family,
        run=identity.run,
        seed=int(out.task.info.get("seed", 100 * identity.task + identity.run)),
        pipeline=identity.pipeline,
        model=identity.model,
        settings={**agent.model_dump(mode="json"), "overrides": list(identity.overrides)},
        instruction=out.task.instruction,
        initial_plan=out.task.plan,
        initial_frame_sha256=out.initial_frame_sha256,
        steps=tuple(out.steps),
        replans=tuple(out.replans),
        goals=out.goals,
        goals_satisfied=satisfied,
        goals_total=len(out.goals),
        success=success,
        end_reason=out.end_reason,
        failure=failure,
        failure_message=out.failure_message if failure else "",
        wall_time_s=time.perf_counter() - started,
    )
