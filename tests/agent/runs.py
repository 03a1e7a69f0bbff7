"""Test helpers: episodes run through the real composition (``Runtime``), in this process."""

from __future__ import annotations

from typing import Any

from lera_flow.agent.records import EpisodeRecord
from lera_flow.envs.base import Environment
from lera_flow.evaluation.run_spec import RunSpec
from lera_flow.evaluation.runtime import Runtime


def runtime(env: str = "fake", environment: Environment | None = None, **spec: Any) -> Runtime:
    """A ``Runtime`` for ``env`` (or the given instance), no response cache unless asked."""
    values: dict[str, Any] = {"env": env, "jobs": 1, "progress": False, "router": {"cache_mode": "off"}}
    values.update(spec)
    return Runtime(RunSpec(**values), environment=environment)


def episode(environment: Environment | str, task: int, run: int, pipeline: str = "none",
            model: str = "reference", frames_dir: str | None = None, **spec: Any) -> EpisodeRecord:
    """One episode of ``pipeline`` @ ``model`` on an environment instance or name."""
    name = environment if isinstance(environment, str) else "fake"
    instance = None if isinstance(environment, str) else environment
    values: dict[str, Any] = {"env": name, "jobs": 1, "progress": False, "router": {"cache_mode": "off"},
                              "pipelines": [pipeline], "models": [model]}
    values.update(spec)
    return Runtime(RunSpec(**values), environment=instance, frames_dir=frames_dir).run((pipeline, model, task, run))
