"""The LERa tabletop experiment in PyBullet: ``TabletopEnv`` and its ten tasks.

Importing this package imports PyBullet; ``lera_flow.envs.make_env`` does it
on demand. ``describe_tasks()`` is what ``lera-flow tasks --env tabletop`` prints.
"""

from __future__ import annotations

from lera_flow.envs.tabletop.env import TabletopEnv, scenario_seed
from lera_flow.envs.tabletop.tasks import TASK_SPECS, TASK_TABLE, TASKS, GoalPair, TaskSpec

__all__ = [
    "TASKS",
    "TASK_SPECS",
    "TASK_TABLE",
    "GoalPair",
    "TabletopEnv",
    "TaskSpec",
    "describe_tasks",
    "scenario_seed",
]


def describe_tasks() -> str:
    """The task table as text: id, instruction, objects, goal pairs, plan length."""
    lines = []
    for task in TASKS:
        lines.append(f"{task.task_id:>2}. {task.instruction}")
        lines.append(f"    objects: {', '.join(task.objects)}")
        lines.append(f"    goals:   {'; '.join(task.goals)}")
        lines.append(f"    plan:    {len(task.plan)} actions: {task.plan}")
    return "\n".join(lines)
