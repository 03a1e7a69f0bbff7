"""Shared fixtures: one ``VirtualHomeEnv`` (ChaOS) and one EAI ``GraphTasksEnv`` per test session,
and one Oracle pass over all episodes of each."""

from __future__ import annotations

import re
from dataclasses import dataclass

import pytest

from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.action_schemas.validator import Violation, validate_plan
from lera_flow.envs.base import GoalStatus, StepOutcome, Task
from lera_flow.envs.virtualhome import VirtualHomeEnv, eai_material
from lera_flow.envs.virtualhome.env_graph_tasks import GraphTasksEnv
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.envs.virtualhome.simulator import name_equivalence, simulator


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


@dataclass(frozen=True)
class SkipRun:
    """An EAI task's script executed with failed steps skipped (the environment's default Oracle)."""

    task: Task
    outcomes: tuple[StepOutcome, ...]
    goals: tuple[GoalStatus, ...]
    raw_executes: bool | None
    """For an unchanged task: whether the shipped simulator alone runs its whole script."""
    same_end: bool | None
    """For an unchanged task the raw simulator runs: whether it ends in the same graph as the episode."""
    violations: tuple[Violation, ...]
    """What the schema's symbolic check finds in the script, from the start graph's facts."""


def raw_simulator_run(env: GraphTasksEnv, task: Task) -> dict | None:
    """The graph the shipped simulator alone (no wrapper checks) ends in, running the whole
    script step by step from the shipped graph; None if a step fails."""
    sim = simulator()
    script = eai_material.programs()[task.info["program_id"]].script
    lines = [re.sub(r"\((\d+)\.(\d+)\)", r"(\2)", line) for line in script]
    graph = env.scene_graph(task.task_id)
    state = sim.environment.EnvironmentState(graph, name_equivalence(), instance_selection=True)
    executor = sim.execution.ScriptExecutor(graph, name_equivalence())
    for line in lines:
        ok, state = executor.execute_one_step(sim.scripts.read_script_from_list_string([line]), state, in_place=True)
        if not ok:
            return None
    return state.to_dict()


def _edges(graph: dict) -> set[tuple[int, str, int]]:
    return {(e["from_id"], e["relation_type"], e["to_id"]) for e in graph["edges"]}


@pytest.fixture(scope="session")
def eai_env() -> GraphTasksEnv:
    return GraphTasksEnv(VirtualHomeOptions(suite="eai"))


@pytest.fixture(scope="session")
def eai_runs(eai_env: GraphTasksEnv) -> dict[int, SkipRun]:
    schema = load_action_schema("virtualhome")
    out = {}
    for task in eai_env.tasks():
        eai_env.reset(task.task_id, 0)
        violations = tuple(validate_plan(task.plan, schema, facts=eai_env.symbolic_facts()))
        outcomes = tuple(eai_env.execute(a) for a in task.plan)
        raw = raw_simulator_run(eai_env, task) if task.info["variant"] == "original" else None
        same = None if raw is None else _edges(raw) == _edges(eai_env.graph_dict())
        executes = None if task.info["variant"] != "original" else raw is not None
        out[task.task_id] = SkipRun(task, outcomes, eai_env.goal_status(), executes, same, violations)
    return out
