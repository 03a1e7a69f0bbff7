"""``lera-flow tasks [--env NAME] [--env-opt KEY=VALUE]``: print an environment's task suite.

The environment's entry provides ``describe_tasks(options) -> str`` (light: it
imports no simulator), so a new environment plugs in without editing this file.
"""

from __future__ import annotations

import argparse

from lera_flow.errors import UsageError


def describe(env: str, env_options: list[str] | None = None) -> str:
    """The task listing of environment ``env`` under the given ``--env-opt`` values."""
    from lera_flow.envs import get_entry

    entry = get_entry(env)
    options = entry.options_from(env_options or ())
    if entry.describe_tasks is None:
        raise UsageError(f"environment {env!r} does not describe its tasks")
    return str(entry.describe_tasks(options))


def task_list(env: str, env_options: list[str] | None = None) -> list[dict]:  # type: ignore[type-arg]
    """Every task of ``env`` as plain data (builds the environment)."""
    from lera_flow.envs import get_entry

    entry = get_entry(env)
    environment = entry.build(entry.options_from(env_options or ()))
    try:
        return [task.model_dump(mode="json") for task in environment.tasks()]
    finally:
        environment.close()


def main(args: argparse.Namespace) -> int:
    if args.json:
        import json

        print(json.dumps(task_list(args.env, args.env_options), indent=2))
    else:
        print(describe(args.env, args.env_options))
    return 0
