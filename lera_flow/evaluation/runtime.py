"""``Runtime``: what the episodes of one process share, each part built once.

A worker (the calling process, a worker process, a Ray actor) builds one
``Runtime`` from the run's ``RunSpec``: the environment (shared by its
concurrent episodes through leases), each pipeline x model loaded and
resolved, one router with its response cache and the run's shared limits. It
is the only place where these are composed; there are no process-wide
registries. ``RunRecipe`` is the picklable recipe an executor hands each worker.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

from lera_flow.agent.episode import ORACLE_PIPELINE, EpisodeIdentity, Replanning, frame_writer, run_episode
from lera_flow.agent.lease import SharedEnvironment
from lera_flow.agent.options import AgentOptions
from lera_flow.agent.records import EpisodeKey, EpisodeRecord
from lera_flow.cache.keys import EpisodeCalls
from lera_flow.envs.base import Environment, EnvTraits
from lera_flow.evaluation.run_spec import RunSpec
from lera_flow.pipeline.pipeline_spec import Pipeline
from lera_flow.pipeline.result import ReplanInputs, ReplanResult
from lera_flow.router.run_limits import RunLimits

if TYPE_CHECKING:
    from lera_flow.action_schemas.action_schema import ActionSchema

SIMULATOR_ALLOWANCE_MB = 256.0
"""Memory a worker may spend on extra environments, one per episode in flight (see
``EnvironmentEntry.simulator_mb``): past it, episodes share one and replay on retake."""


def environment_traits(spec: RunSpec, environment: Environment | None = None) -> EnvTraits:
    """The run environment's traits: its entry's, or what a built ``environment`` says of
    itself (``info()``: a remote server's). No simulator is built here."""
    from lera_flow.envs import get_entry

    return get_entry(spec.env).traits(environment)


def resolved_agent(spec: RunSpec, traits: EnvTraits | None = None) -> AgentOptions:
    """The spec's agent options with the Oracle policy filled in from the environment's
    ``traits`` (default: its entry's; a remote server says its own)."""
    if spec.agent.oracle_policy is not None:
        return spec.agent
    policy = (traits or environment_traits(spec)).oracle_policy
    return spec.agent.model_copy(update={"oracle_policy": policy})


def action_schema_of(spec: RunSpec, environment: Environment | None = None) -> "str | ActionSchema":
    """The action schema the environment's plans are written in (no simulator is built): its
    name, or the schema itself when the environment supplies one (a remote server sends its own)."""
    if environment is not None:
        supplied = environment.supplied_action_schema()
        if supplied is not None:
            return supplied
    return environment_traits(spec, environment).action_schema


def load_run_pipeline(spec: RunSpec, name: str, model: str, action_schema: "str | ActionSchema") -> Pipeline:
    """Pipeline ``name`` as this run executes it: overrides, default model, the env's schema."""
    from lera_flow.pipeline.loader import load_pipeline

    return load_pipeline(name, search_path=spec.search_path, overrides=spec.overrides,
                         default_model=model, action_schema=action_schema)


def simulators(simulator_mb: float | None, episodes_at_once: int) -> int:
    """Environments a process holds: one per episode at once, within ``SIMULATOR_ALLOWANCE_MB``."""
    if simulator_mb is None or simulator_mb <= 0:
        return 1
    return max(1, min(episodes_at_once, 1 + int(SIMULATOR_ALLOWANCE_MB // simulator_mb)))


class Runtime:
    """Builds and owns the shared parts of one process's episodes (thread-safe)."""

    def __init__(
        self,
        spec: RunSpec,
        *,
        limits: RunLimits | None = None,
        environment: Environment | None = None,
        frames_dir: str | None = None,
        episodes_at_once: int = 1,
    ) -> None:
        """``episodes_at_once``: how many episodes this process runs concurrently (its
        environment pool grows up to that many, within the simulator allowance)."""
        self.spec = spec
        self.episodes_at_once = episodes_at_once
        self.limits = limits
        self.agent = resolved_agent(spec)
        self.frames_dir = frames_dir
        self._lock = threading.RLock()
        self._environment = SharedEnvironment(environment) if environment is not None else None
        self._pipelines: dict[tuple[str, str], Pipeline] = {}
        self._traits: EnvTraits | None = None
        self._router: Any = None
        self._frame_sink = frame_writer(frames_dir)
        self._env_options = spec.env_options.model_dump(mode="json")

    # -- the parts ----------------------------------------------------------------
    @property
    def environment(self) -> SharedEnvironment:
        with self._lock:
            if self._environment is None:
                from lera_flow.envs import get_entry

                entry = get_entry(self.spec.env)
                options = self.spec.env_options
                self._environment = SharedEnvironment(entry.build(options), spawn=lambda: entry.build(options),
                                                      size=simulators(entry.simulator_mb, self.episodes_at_once))
            return self._environment

    @property
    def traits(self) -> EnvTraits:
        """The environment's traits, refined by the instance this process built (asked once)."""
        with self._lock:
            if self._traits is None:
                self._traits = environment_traits(self.spec, self.environment.env)
            return self._traits

    def pipeline(self, name: str, model: str) -> Pipeline:
        with self._lock:
            key = (name, model)
            if key not in self._pipelines:
                schema = action_schema_of(self.spec, self._environment.env if self._environment else None)
                self._pipelines[key] = load_run_pipeline(self.spec, name, model, schema)
            return self._pipelines[key]

    @property
    def router(self) -> Any:
        with self._lock:
            if self._router is None:
                from lera_flow.router.build import build_router

                limiter = self.limits.limiter() if self.limits is not None else None
                accounting = self.limits.accounting() if self.limits is not None else None
                self._router = build_router(self.spec.router, limiter=limiter, accounting=accounting)
            return self._router

    def replanner(self, pipeline_name: str, model: str, calls: EpisodeCalls | None = None) -> Replanning:
        """How a pipeline x model replans: the runner bound to this router, and what it reads.
        ``calls`` counts one episode's calls, so each call is its own sample in the cache."""
        if pipeline_name == ORACLE_PIPELINE:
            return Replanning(None)
        from lera_flow.pipeline.runner import run_pipeline

        pipeline = self.pipeline(pipeline_name, model)
        router = self.router

        def replan(inputs: ReplanInputs) -> ReplanResult:
            return run_pipeline(pipeline, inputs, router, episode=calls)

        frames = pipeline.spec.frames if pipeline.uses_frame_history else None
        return Replanning(replan, pipeline.uses_image, frames)

    # -- episodes -----------------------------------------------------------------
    def run(self, key: EpisodeKey) -> EpisodeRecord:
        """Run episode ``key`` (pipeline, model, task, run); safe to call from many threads."""
        pipeline, model, task, run = key
        replanning = self.replanner(pipeline, model, EpisodeCalls(self.spec.env, task, run))
        identity = EpisodeIdentity(env=self.spec.env, env_options=self._env_options, pipeline=pipeline,
                                   model=model, task=task, run=run, overrides=tuple(self.spec.overrides))
        lease = self.environment.lease()
        try:
            return run_episode(identity, lease, replanning, agent=self.agent, frame_sink=self._frame_sink,
                               text_observations=self.traits.text_observations)
        finally:
            lease.finish()

    def warm_up(self, keys: Sequence[EpisodeKey], *, remote: bool = False) -> None:
        """Build everything the first episodes need: the scene (one reset), each pipeline and
        the router, and litellm's lazily built internals when a remote provider is used."""
        pairs = sorted({(p, m) for p, m, _, _ in keys})
        if keys:
            lease = self.environment.lease()
            try:
                lease.reset(keys[0][2], keys[0][3])
            finally:
                lease.finish()
        for pipeline, model in pairs:
            self.replanner(pipeline, model)
        if remote:
            from lera_flow.router.litellm_provider import warm_litellm

            warm_litellm()

    def close(self) -> None:
        with self._lock:
            if self._router is not None and self._router.cache is not None:
                self._router.cache.close()
            if self._environment is not None:
                self._environment.close()


@dataclass(frozen=True)
class RunRecipe:
    """The picklable recipe each worker turns into its ``Runtime`` (a ``WorkerRecipe``)."""

    spec: RunSpec
    frames_dir: str | None
    warm_keys: tuple[EpisodeKey, ...] = field(default_factory=tuple)
    """One key per pipeline x model (and the first scenario) to build before any episode."""
    remote: bool = False
    """A provider outside this process is called: import and warm litellm."""
    threads: int = 1
    """Episodes each worker runs at once."""

    def preload(self) -> list[str]:
        modules = ["lera_flow.evaluation.runtime", "lera_flow.pipeline.runner", "lera_flow.router"]
        from lera_flow.envs import environment_names, get_entry

        if self.spec.env in environment_names():
            modules.append(get_entry(self.spec.env).factory.partition(":")[0])
        if self.remote:
            modules.append("litellm")
        return modules

    def start(self, limits: RunLimits) -> Runtime:
        runtime = Runtime(self.spec, limits=limits, frames_dir=self.frames_dir, episodes_at_once=self.threads)
        runtime.warm_up(self.warm_keys, remote=self.remote)
        return runtime
