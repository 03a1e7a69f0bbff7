"""Environments that live in another process, driven over HTTP: ``--env remote``.

``RemoteEnv`` (``env.py``) speaks the protocol of ``protocol.py`` to a server:
``lera-flow serve-env`` (``server.py``) for the built-in environments, or a
user's own wrapper of their simulator (``docs/remote-env.md``). Importing
this package imports neither httpx nor FastAPI.
"""

from __future__ import annotations

from lera_flow.envs.entry import EnvironmentEntry
from lera_flow.envs.remote.options import RemoteOptions

__all__ = ["ENTRY", "RemoteOptions", "describe_tasks"]


def describe_tasks(options: RemoteOptions | None = None) -> str:
    """The server's task suite (one call to it), like ``lera-flow tasks`` prints for the built-ins."""
    from lera_flow.envs.remote.env import RemoteEnv

    env = RemoteEnv(options or RemoteOptions())
    try:
        info, tasks = env.info(), env.tasks()
    finally:
        env.close()
    lines = [f"remote environment {info.name!r} at {env.url}: {len(tasks)} tasks, action schema "
             f"{info.action_schema}, {info.runs_per_task} run(s) per task", ""]
    for task in tasks:
        lines.append(f"{task.task_id:>3}. {task.instruction}")
        lines.append(f"     goals: {'; '.join(task.goals)}")
        lines.append(f"     plan ({len(task.plan)} actions): {task.plan}")
    return "\n".join(lines)


ENTRY = EnvironmentEntry(
    name="remote",
    description="an environment in another process, over HTTP (lera-flow serve-env, or your own server; "
    "docs/remote-env.md)",
    factory="lera_flow.envs.remote.env:RemoteEnv",
    options=RemoteOptions,
    action_schema="(the server's)",
    runs_per_task=10,
    oracle_policy="skip",
    describe_tasks=describe_tasks,
)
