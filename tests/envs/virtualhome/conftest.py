"""Shared fixtures: one ``VirtualHomeEnv`` per test session and one Oracle pass over all episodes."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from lera_flow.envs.base import StepOutcome, Task
from lera_flow.envs.virtualhome import VirtualHomeEnv


@dataclass(frozen=True)
class OracleRun:
    """The ground-truth plan executed with failed steps skipped (the paper's Oracle)."""

    task: Task
    outcomes: tuple[StepOutcome, ...]
    success: bool


@pytest.fixture(scope="session")
def vh_env() -> VirtualHomeEnv:
    env = VirtualHomeEnv()
    yield env
    env.close()


@pytest.fixture(scope="session")
def oracle_runs(vh_env: VirtualHomeEnv) -> dict[int, OracleRun]:
    runs = {}
    for task in vh_env.tasks():
        vh_env.reset(task.task_id, 0)
        outcomes = tuple(vh_env.execute(a) for a in task.plan)
        success = all(g.satisfied for g in vh_env.goal_status())
        runs[task.task_id] = OracleRun(task, outcomes, success)
    return runs
