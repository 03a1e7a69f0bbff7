"""One episode as a pure, picklable function: ``run_episode(settings) -> EpisodeRecord``.

``EpisodeSettings`` names everything an episode depends on (environment and its
options, task, run, pipeline and overrides, model, router and cache settings,
agent options); ``run_episode`` builds the pieces in-process and runs
``lera_flow.agent.loop.Agent``. Environments, pipelines and routers are cached
per process so a pool worker reuses its PyBullet scene across episodes.
"""

from __future__ import annotations

import json
import os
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
from lera_flow.pipeline.result import ReplanInputs, ReplanResult
from lera_flow.pipeline.spec import FrameHistory

ORACLE = "none"
"""Pipeline name of the Oracle agent: no replanning (see ``AgentOptions.oracle_policy``)."""

_ENVS: dict[str, Environment] = {}
_PIPELINES: dict[str, Any] = {}
_ROUTERS: dict[str, Any] = {}


class EpisodeSettings(BaseModel):
    """Everything one episode depends on; a plain value that pickles."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    env: str = "tabletop"
    env_options: dict[str, Any] = Field(default_factory=dict)
    task: int
    run: int
    pipeline: str = "lera"
    """Pipeline name or file; ``none`` is the Oracle agent."""
    overrides: tuple[str, ...] = ()
    """``--set key=value`` overrides applied when loading the pipeline."""
    model: str = "reference"
    search_path: tuple[str, ...] = ()
    router: dict[str, Any] = Field(default_factory=lambda: {"cache_mode": "off"})
    """Keyword arguments of ``lera_flow.router.RouterSettings`` (cache mode and dir too)."""
    agent: AgentOptions = AgentOptions()
    frames_dir: str | None = None
    """Where frames are written as ``<sha256>.png``; None keeps only their hashes."""

    @property
    def is_oracle(self) -> bool:
        return self.pipeline == ORACLE

    def agent_settings(self) -> dict[str, Any]:
        settings = resolved_agent_options(self.env, self.agent).model_dump(mode="json")
        settings["overrides"] = list(self.overrides)
        return settings


def resolved_agent_options(env: str, agent: AgentOptions) -> AgentOptions:
    """``agent`` with the Oracle policy filled in from the environment's default."""
    if agent.oracle_policy is not None:
        return agent
    from lera_flow.envs import environment_names, get_entry

    policy = get_entry(env).oracle_policy if env in environment_names() else "skip"
    return agent.model_copy(update={"oracle_policy": policy})


def normalized_env_options(env: str, options: dict[str, Any]) -> dict[str, Any]:
    """Every option of a registered environment, validated, defaults included (a
    ``UsageError`` names a bad one); an environment injected by a test keeps its own."""
    from lera_flow.envs import environment_names, get_entry

    if env not in environment_names():
        return dict(options)
    return get_entry(env).parse_options(options).model_dump(mode="json")


def is_reference_model(model: str | None) -> bool:
    """True for the privileged ``reference`` provider (the only one that gets hints)."""
    from lera_flow.router.reference import is_reference

    return is_reference(model)


def _key(*parts: Any) -> str:
    return json.dumps(parts, sort_keys=True, default=str)


def get_env(name: str, options: dict[str, Any]) -> Environment:
    """This process's environment for (name, options), built once."""
    key = _key(name, options)
    env = _ENVS.get(key)
    if env is None:
        from lera_flow.envs import make_env

        env = _ENVS[key] = make_env(name, options)
    return env


def register_env(name: str, options: dict[str, Any], env: Environment) -> None:
    """Use ``env`` for (name, options) in this process (tests inject fakes this way)."""
    _ENVS[_key(name, options)] = env


def env_action_schema(name: str, options: dict[str, Any]) -> str:
    """The action schema an environment's plans are written in (builds no simulator)."""
    registered = _ENVS.get(_key(name, options))
    if registered is not None:
        return registered.action_schema
    from lera_flow.envs import get_entry

    return get_entry(name).action_schema


def pipeline_overrides(env: str, options: dict[str, Any], overrides: tuple[str, ...]) -> tuple[str, ...]:
    """``overrides`` for loading a pipeline to run on ``env``: the environment's action
    schema comes first, so plans are in its language unless the user's own
    ``--set action_schema=...`` (applied later) says otherwise."""
    return (f"action_schema={env_action_schema(env, options)}", *overrides)


def get_pipeline(settings: EpisodeSettings) -> Any:
    key = _key(settings.env, settings.env_options, settings.pipeline, settings.overrides,
               settings.model, settings.search_path)
    pipeline = _PIPELINES.get(key)
    if pipeline is None:
        from lera_flow.pipeline.loader import load_pipeline

        pipeline = _PIPELINES[key] = load_pipeline(
            settings.pipeline,
            search_path=settings.search_path,
            overrides=pipeline_overrides(settings.env, settings.env_options, settings.overrides),
            default_model=settings.model,
        )
    return pipeline


def get_router(settings: EpisodeSettings) -> Any:
    """This process's router for the settings (one response cache, one accounting).

    In a pool worker the concurrency slots and the budget come from the run-wide
    shared objects (``lera_flow.evaluation.limits``)."""
    key = _key(settings.router)
    router = _ROUTERS.get(key)
    if router is None:
        from lera_flow.evaluation.limits import current_accounting, current_limiter
        from lera_flow.router import Router, RouterSettings

        rs = RouterSettings(**settings.router)
        cache = None
        if rs.cache_mode != "off":
            from lera_flow.cache.store import ResponseCache

            cache = ResponseCache(rs.cache_dir, rs.cache_mode)
        router = _ROUTERS[key] = Router(
            rs,
            cache,
            limiter=current_limiter(rs.max_concurrency),
            accounting=current_accounting(rs.budget_usd, rs.max_calls),
        )
    return router


def stage_models(pipeline: Any, default_model: str) -> list[str]:
    return [stage.node.model or default_model for stage in pipeline.stages]


def _frame_writer(frames_dir: str | None) -> Callable[[Image], None] | None:
    if frames_dir is None:
        return None
    directory = Path(frames_dir)

    def write(image: Image) -> None:
        target = directory / f"{image.sha256}.png"
        if target.exists():
            return
        directory.mkdir(parents=True, exist_ok=True)
        tmp = directory / f".{image.sha256}.{os.getpid()}.tmp"
        tmp.write_bytes(image.png)
        os.replace(tmp, target)  # content-addressed: concurrent writers agree

    return write


class Replanning(NamedTuple):
    """What the agent needs to know about the settings' pipeline."""

    replanner: Replanner | None
    uses_image: bool = False
    wants_hints: bool = False
    frame_history: FrameHistory | None = None
    """Set when a stage reads ``input.images`` (the pipeline's ``frames``)."""


def _replanner(settings: EpisodeSettings) -> Replanning:
    """The replanner for the settings' pipeline and how the agent must feed it."""
    if settings.is_oracle:
        return Replanning(None)
    from lera_flow.pipeline.runner import run_pipeline

    pipeline = get_pipeline(settings)
    router = get_router(settings)
    models = stage_models(pipeline, settings.model)

    def replan(inputs: ReplanInputs) -> ReplanResult:
        return run_pipeline(pipeline, inputs, router, search_path=settings.search_path)

    frames = pipeline.spec.frames if pipeline.uses_frame_history else None
    return Replanning(replan, bool(pipeline.uses_image), any(is_reference_model(m) for m in models), frames)


def prepare(settings: EpisodeSettings) -> None:
    """Build and cache what an episode of ``settings`` needs in this process (the
    scene, by one reset; the pipeline; the router), so that the first episode
    does not pay for it. Optional: ``run_episode`` builds them on demand."""
    get_env(settings.env, settings.env_options).reset(settings.task, settings.run)
    _replanner(settings)


def run_episode(settings: EpisodeSettings) -> EpisodeRecord:
    """Run one scenario and return its record. Replan failures are recorded, not raised."""
    started = time.perf_counter()
    env = get_env(settings.env, settings.env_options)
    replanning = _replanner(settings)
    agent = Agent(
        env,
        replanner=replanning.replanner,
        checker=Checker(settings.agent.checker_flip_p, task=settings.task, run=settings.run),
        uses_image=replanning.uses_image,
        wants_hints=replanning.wants_hints,
        frame_history=replanning.frame_history,
        max_replans=settings.agent.max_replans,
        save_frames=settings.agent.save_frames,
        frame_sink=_frame_writer(settings.frames_dir),
        oracle_policy=resolved_agent_options(settings.env, settings.agent).oracle_policy or "skip",
    )
    out = agent.run(settings.task, settings.run)
    satisfied = sum(1 for g in out.goals if g.satisfied)
    success = bool(out.goals) and satisfied == len(out.goals)
    failure: FailureCategory | None = None
    if not success:
        reason = out.end_reason
        failure = reason if reason not in ("done", "plan_exhausted", "oracle_stopped") else "goal_not_reached"
    return EpisodeRecord(
        env=settings.env,
        env_options=settings.env_options,
        task=settings.task,
        family=out.task.family,
        run=settings.run,
        seed=int(out.task.info.get("seed", 100 * settings.task + settings.run)),
        pipeline=settings.pipeline,
        model=settings.model,
        settings=settings.agent_settings(),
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
