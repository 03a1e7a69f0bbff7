"""``EnvironmentEntry``: what lera-flow knows about an environment before building it.

An entry names the adapter class (imported only when an environment is built),
its options model, its action schema, its default runs per task and the
Oracle's default policy, so the CLI can validate ``--env-opt`` and list tasks
and options without importing a simulator. Built-in and third-party
environments are found through the ``lera_flow.environments`` entry-point
group (``lera_flow.envs.registry``).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, Callable, Literal, Mapping

from lera_flow.envs.base import EnvOptions, Environment

OraclePolicy = Literal["stop", "skip"]


@dataclass(frozen=True)
class EnvironmentEntry:
    name: str
    description: str
    factory: str
    """``'module:Class'`` of the adapter; the class takes one ``options`` argument."""
    options: type[EnvOptions]
    action_schema: str
    """Name of the action schema its plans are written in."""
    runs_per_task: int = 10
    oracle_policy: OraclePolicy = "skip"
    """What the Oracle (no replanner) does after a reported failure by default."""
    oracle_policy_reason: str = ""
    text_observations: bool = False
    """Models are shown ``observe().text`` (an environment without a camera)."""
    privileged: bool = True
    """It can give the ``reference`` provider its true state (``reference_hints``)."""
    describe_tasks: Callable[[Any], str] | None = None
    """``describe_tasks(options) -> str`` for ``lera-flow tasks`` (light: no simulator)."""
    task_ids: Callable[[Any], list[int]] | None = None
    """``task_ids(options)``, light (no simulator); without it a run builds the
    environment in the parent process only to list its tasks."""
    simulator_mb: float | None = None
    """Resident memory one more instance costs a process. Set, a worker may build one
    per episode in flight (within ``evaluation.runtime.SIMULATOR_ALLOWANCE_MB``), so
    an episode that waited on a model call never replays; None: one per process."""

    def adapter(self) -> type:
        module_name, _, attr = self.factory.partition(":")
        return getattr(importlib.import_module(module_name), attr)

    def parse_options(self, values: EnvOptions | Mapping[str, Any] | None) -> EnvOptions:
        """``values`` validated as this environment's options (a ``UsageError`` if not)."""
        if isinstance(values, self.options):
            return values
        from lera_flow.options import validate_options

        return validate_options(
            dict(values or {}), self.options, flag="--env-opt", owner=f"environment {self.name!r}"
        )

    def build(self, options: EnvOptions | Mapping[str, Any] | None = None) -> Environment:
        return self.adapter()(self.parse_options(options))
