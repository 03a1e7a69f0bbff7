"""``RunSpec``: the one configuration of a run, from the CLI, the Python API or ``run.json``.

It nests the router's settings (``RouterSettings``), the environment's options
(validated by that environment's own options model) and the agent's options
(``AgentOptions``). The CLI takes its defaults from these fields, so every
default lives in one place. ``experiment()`` is the part that shapes the
episode records (what ``--resume`` must find unchanged); the rest (jobs,
executor, cache, timeouts, budget) may change between a kill and a resume.
"""

from __future__ import annotations

import os
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, SerializeAsAny, field_serializer, model_validator

from lera_flow import defaults
from lera_flow.agent.episode import ORACLE_PIPELINE
from lera_flow.agent.options import AgentOptions
from lera_flow.envs.base import EnvOptions
from lera_flow.router.settings import RouterSettings, redact_url

Executor = Literal["local", "ray"]
EXPERIMENT_FIELDS = ("env", "env_options", "pipelines", "models", "agent", "overrides")
"""The fields of ``RunSpec`` that shape the records (with the resolved tasks and runs)."""


def default_jobs() -> int:
    """One worker process per core."""
    return max(1, os.cpu_count() or 1)


class RunSpec(BaseModel):
    """A benchmark run: which episodes, how to run them, where to write them."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    env: str = Field("tabletop", description="environment name (`lera-flow envs` lists them)")
    env_options: SerializeAsAny[EnvOptions] = Field(
        default_factory=EnvOptions, description="the environment's options (its own options model)"
    )
    pipelines: list[str] = Field(default_factory=lambda: [defaults.DEFAULT_PIPELINE], min_length=1,
                                 description="pipeline names or files; 'none' is the Oracle")
    models: list[str] = Field(default_factory=lambda: [defaults.DEFAULT_MODEL], min_length=1,
                              description="litellm model strings, or reference")
    tasks: str = Field("all", description="'all' or task ids, e.g. 1,3,5 or 2-4")
    runs: int | None = Field(None, ge=1, le=100_000,
                             description="runs per task (default: the environment's)")
    agent: AgentOptions = Field(default_factory=AgentOptions)
    router: RouterSettings = Field(default_factory=RouterSettings)
    overrides: list[str] = Field(default_factory=list, description="--set KEY=VALUE pipeline overrides")
    search_path: list[str] = Field(default_factory=list)
    jobs: int = Field(default_factory=default_jobs, ge=1, le=256, description="worker processes")
    executor: Executor = Field("local", description="local processes and threads, or a Ray cluster")
    ray_address: str | None = Field(None, description="an existing Ray cluster (default: a local instance)")
    out: str | None = Field(None, description="run directory (default: runs/<timestamp>)")
    resume: bool = Field(False, description="continue the run in out, skipping finished episodes")
    progress: bool = Field(True, description="a progress bar on a terminal, progress lines in logs")

    @model_validator(mode="before")
    @classmethod
    def _environment_options(cls, data: Any) -> Any:
        """``env_options`` given as a mapping is validated by the environment's own model."""
        if isinstance(data, dict) and not isinstance(data.get("env_options"), EnvOptions):
            from lera_flow.envs import environment_names, get_entry

            env = data.get("env", "tabletop")
            options = data.get("env_options") or {}
            if env in environment_names():
                data = {**data, "env_options": get_entry(env).parse_options(dict(options))}
            elif options:
                from lera_flow.lookup import not_found

                raise ValueError(str(not_found("environment", env, environment_names())))
        return data

    @model_validator(mode="after")
    def _unique(self) -> "RunSpec":
        for name, values in (("--pipeline", self.pipelines), ("--model", self.models)):
            dupes = sorted({v for v in values if values.count(v) > 1})
            if dupes:
                raise ValueError(f"{name}: {', '.join(dupes)} given more than once")
        return self

    @field_serializer("router")
    def _router_without_credentials(self, router: RouterSettings) -> dict[str, Any]:
        dumped = router.model_dump(mode="json")  # api_key is excluded by the model itself
        dumped["api_base"] = redact_url(dumped.get("api_base"))
        return dumped

    @property
    def has_replanning(self) -> bool:
        return any(p != ORACLE_PIPELINE for p in self.pipelines)

    def experiment(self) -> dict[str, Any]:
        """The fields that shape the records, as JSON data."""
        return self.model_dump(mode="json", include=set(EXPERIMENT_FIELDS))
