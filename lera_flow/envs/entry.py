"""``EnvironmentEntry``: what lera-flow knows about an environment before building it.

An entry names the factory of the adapter (``module:name`` of a class or a
function, imported only when an environment is built), its options model
(``--env-opt KEY=VALUE`` is read here, ``options_from``) and its traits
(``traits()``: action schema, runs per task, Oracle policy, text or images,
privileged hints), which a built instance may refine through ``info()``. So the CLI
validates options and lists tasks without importing a simulator. Built-in and
third-party environments are found through the ``lera_flow.environments``
entry-point group (``lera_flow.envs``).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

from lera_flow.envs.base import EnvOptions, Environment, EnvTraits, OraclePolicy

__all__ = ["EnvironmentEntry", "OraclePolicy"]


@dataclass(frozen=True)
class EnvironmentEntry:
    name: str
    description: str
    factory: str
    """``'module:name'`` of the adapter class, or of a function building one; it takes one ``options`` argument."""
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

    def traits(self, environment: Environment | None = None) -> EnvTraits:
        """What this environment is like: the entry's traits, or what the built
        ``environment`` says of itself in ``info()`` (a remote server's own)."""
        refined = environment.info() if environment is not None else None
        if refined is not None:
            return refined
        return EnvTraits(action_schema=self.action_schema, runs_per_task=self.runs_per_task,
                         text_observations=self.text_observations, oracle_policy=self.oracle_policy,
                         hints=self.privileged)

    def options_from(self, assignments: Sequence[str] = ()) -> EnvOptions:
        """The ``--env-opt KEY=VALUE`` values, validated by this environment's options model."""
        from lera_flow.option_assignments import parse_assignments

        return parse_assignments(list(assignments), self.options, flag="--env-opt",
                                 owner=f"environment {self.name!r}")

    def parse_options(self, values: EnvOptions | Mapping[str, Any] | None) -> EnvOptions:
        """``values`` validated as this environment's options (a ``UsageError`` if not)."""
        if isinstance(values, self.options):
            return values
        from lera_flow.option_assignments import validate_options

        return validate_options(
            dict(values or {}), self.options, flag="--env-opt", owner=f"environment {self.name!r}"
        )

    def build(self, options: EnvOptions | Mapping[str, Any] | None = None) -> Environment:
        return self.adapter()(self.parse_options(options))
