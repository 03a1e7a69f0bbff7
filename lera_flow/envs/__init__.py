"""Environment registry: names to ``EnvironmentEntry`` values, found by entry point.

An environment registers under the ``lera_flow.environments`` entry-point group
(``name = "package.module:ENTRY"``, an ``EnvironmentEntry``); a third-party
package adds one by being installed. The built-ins are listed here too, so a
checkout that was never installed still finds them. Importing this package
imports no simulator; ``make_env`` imports one on demand.
"""

from __future__ import annotations

import importlib
from functools import lru_cache
from typing import Any, Mapping

from lera_flow.envs.base import EnvOptions, Environment
from lera_flow.envs.entry import EnvironmentEntry
from lera_flow.entry_points import entry_point_targets
from lera_flow.errors import UsageError
from lera_flow.lookup import find_named

ENTRY_POINT_GROUP = "lera_flow.environments"
BUILTIN_ENVIRONMENTS: dict[str, str] = {
    "tabletop": "lera_flow.envs.tabletop:ENTRY",
    "virtualhome": "lera_flow.envs.virtualhome:ENTRY",
    "remote": "lera_flow.envs.remote:ENTRY",
}


@lru_cache(maxsize=1)
def environment_targets() -> dict[str, str]:
    """Environment name -> ``'module:attr'`` of its entry (entry points win over built-ins)."""
    return entry_point_targets(ENTRY_POINT_GROUP, BUILTIN_ENVIRONMENTS)


def environment_names() -> list[str]:
    return sorted(environment_targets())


@lru_cache(maxsize=None)
def get_entry(name: str) -> EnvironmentEntry:
    """The entry of environment ``name`` (imports its light package, not its simulator)."""
    target = find_named("environment", name, dict(sorted(environment_targets().items())))
    module_name, _, attr = target.partition(":")
    try:
        entry = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise UsageError(f"environment {name!r} is registered as {target!r}, which cannot be loaded: {exc}") from None
    if not isinstance(entry, EnvironmentEntry):
        raise UsageError(f"environment {name!r}: {target!r} is not an EnvironmentEntry")
    return entry


def make_env(name: str, options: EnvOptions | Mapping[str, Any] | None = None, **values: Any) -> Environment:
    """Build environment ``name`` with its options (a model, a mapping, or keywords)."""
    if values:
        options = {**dict(options or {}), **values}
    return get_entry(name).build(options)


def runs_per_task(name: str) -> int:
    """How many runs of each task a benchmark makes by default (VirtualHome: 1)."""
    return get_entry(name).runs_per_task
