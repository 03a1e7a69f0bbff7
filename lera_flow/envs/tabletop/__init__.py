"""The LERa tabletop experiment in PyBullet: ``TabletopEnv`` and its ten tasks.

The task table imports nothing heavy; ``TabletopEnv`` (and with it PyBullet)
is imported on first access. ``describe_tasks()`` is what
``lera-flow tasks --env tabletop`` prints.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from lera_flow.envs.entry import EnvironmentEntry
from lera_flow.envs.tabletop.options import TabletopOptions
from lera_flow.envs.tabletop.tasks import TASK_SPECS, TASK_TABLE, TASKS, GoalPair, TaskSpec, tasks_worded

if TYPE_CHECKING:
    from lera_flow.envs.tabletop.env import TabletopEnv, scenario_seed

__all__ = [
    "ENTRY",
    "TASKS",
    "TASK_SPECS",
    "TASK_TABLE",
    "GoalPair",
    "TabletopEnv",
    "TabletopOptions",
    "TaskSpec",
    "describe_tasks",
    "scenario_seed",
]


def describe_tasks(options: TabletopOptions | None = None) -> str:
    """The task table as text: id, instruction, objects, goal pairs, ground-truth plan."""
    tasks = tasks_worded(options.task_text if options is not None else "official")
    lines = [f"tabletop: {len(tasks)} tasks x 10 runs (seed = 100*task + run)", ""]
    for task in tasks:
        lines.append(f"{task.task_id:>2}. {task.instruction}")
        lines.append(f"    objects: {', '.join(task.objects)}")
        lines.append(f"    goals:   {'; '.join(task.goals)}")
        lines.append(f"    plan ({len(task.plan)} actions): {task.plan}")
    return "\n".join(lines)


ENTRY = EnvironmentEntry(
    name="tabletop",
    description="PyBullet tabletop of the LERa paper: an xArm6, blocks and bowls, 10 tasks x 10 runs",
    factory="lera_flow.envs.tabletop.env:TabletopEnv",
    options=TabletopOptions,
    action_schema="tabletop",
    runs_per_task=10,
    oracle_policy="stop",
    oracle_policy_reason=(
        "the official LERa runner (PyBulletExps/utils.py, replanning off) ends the episode at the "
        "first reported failure; Table I's Oracle row (19.00 SR / 32.50 GCR) comes from that rule"
    ),
    describe_tasks=describe_tasks,
    task_ids=lambda options: [task.task_id for task in TASKS],
    simulator_mb=36.0,  # measured: one more scene's physics client (the IK client is shared, robot.shared_ik)
)


def __getattr__(name: str) -> Any:
    if name in ("TabletopEnv", "scenario_seed"):
        from lera_flow.envs.tabletop import env

        return getattr(env, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
