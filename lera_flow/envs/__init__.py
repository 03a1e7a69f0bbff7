"""Environment registry: environment names to lazily imported adapter classes.

Importing this package imports no simulator; ``make_env`` imports one on demand.
"""

from __future__ import annotations

import importlib
from typing import Any

from lera_flow.envs.base import Environment
from lera_flow.errors import UsageError

ENVIRONMENTS: dict[str, str] = {
    "tabletop": "lera_flow.envs.tabletop:TabletopEnv",
    "virtualhome": "lera_flow.envs.virtualhome:VirtualHomeEnv",
}


DEFAULT_RUNS_PER_TASK = 10


def make_env(name: str, **options: Any) -> Environment:
    """Build environment ``name`` with its own options (see each adapter)."""
    return env_class(name)(**options)


def runs_per_task(name: str) -> int:
    """How many runs of each task a benchmark makes by default (VirtualHome: 1)."""
    return int(getattr(env_class(name), "runs_per_task", DEFAULT_RUNS_PER_TASK))


def env_class(name: str) -> type:
    """The adapter class for ``name``, imported on demand (the simulator is not)."""
    try:
        target = ENVIRONMENTS[name]
    except KeyError:
        import difflib

        close = difflib.get_close_matches(name, ENVIRONMENTS, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise UsageError(
            f"unknown environment {name!r} (known: {', '.join(ENVIRONMENTS)}){hint}"
        ) from None
    module_name, _, class_name = target.partition(":")
    return getattr(importlib.import_module(module_name), class_name)
