"""The EAI suite on the real material: unchanged tasks reach their goals, every ChaOS variant
breaks its script, and the reference replanner (through the router) repairs them."""

from __future__ import annotations

import collections
import re

from lera_flow.envs.virtualhome import eai_material
from lera_flow.envs.virtualhome.eai_tasks import (
    CHANGE_KINDS,
    EaiSource,
    excluded,
    instruction_of,
    load_variants,
)
from lera_flow.envs.virtualhome.env_graph_tasks import GraphTasksEnv
from tests.envs.virtualhome.conftest import SkipRun


def test_the_suite_holds_every_defined_task_but_those_it_says_it_leaves_out(eai_env: GraphTasksEnv) -> None:
    tasks = eai_env.tasks()
    original = [t for t in tasks if t.info["variant"] == "original"]
    defined = eai_material.goal_definitions()
    assert {t.info["program_id"] for t in original} == set(defined) - set(excluded())
    assert len(original) == len(defined) - len(excluded()) == 337
    assert set(excluded()) == {"688_1", "339_1", "627_1", "84_1", "93_1"}
    assert len({t.family for t in tasks}) == 26
    assert [t.task_id for t in tasks] == list(range(1, len(tasks) + 1))
    task = next(t for t in original if t.info["program_id"] == "1003_2")
    assert task.instruction == "Write an email. Go to the home office and write an email"
    assert task.instruction == instruction_of(eai_material.programs()["1003_2"])
    assert task.goals == ("executed TYPE", "executed SWITCHOFF")


def test_each_task_vocabulary_holds_every_object_of_its_graph(eai_env: GraphTasksEnv) -> None:
    for task in eai_env.tasks()[:40]:
        nodes = eai_material.initial_nodes(task.info["program_id"])
        assert {f"{n['class_name']} ({n['id']})" for n in nodes} <= set(task.objects)
        assert all(task.vocabulary[f"{n['class_name']} ({n['id']})"] for n in nodes)


def test_the_oracle_reaches_every_goal_of_each_task_the_raw_simulator_executes(
    eai_env: GraphTasksEnv, eai_runs: dict[int, SkipRun]
) -> None:
    checked = 0
    for run in eai_runs.values():
        if run.task.info["variant"] != "original":
            continue
        program = run.task.info["program_id"]
        if not run.raw_executes:
            continue
        assert all(o.success for o in run.outcomes), (program, [o.message for o in run.outcomes if not o.success])
        assert run.goals and all(g.satisfied for g in run.goals), (program, run.goals)
        assert run.same_end, program  # find is find, not walk: the episode ends where the simulator does
        checked += 1
    assert checked == 337


def test_every_variant_makes_its_script_fail_where_it_says(eai_env: GraphTasksEnv, eai_runs: dict[int, SkipRun]) -> None:
    variants = [r for r in eai_runs.values() if r.task.info["variant"] == "changed"]
    assert len(variants) == len(load_variants().variants) >= 200
    for run in variants:
        step = run.task.info["expected_failure_step"]
        first = next(i for i, o in enumerate(run.outcomes) if not o.success)
        assert first == step, run.task.task_id
        assert not all(g.satisfied for g in run.goals), run.task.task_id


def test_variants_record_their_change_and_failure() -> None:
    data = load_variants()
    kinds = collections.Counter(v.change_kind for v in data.variants)
    assert set(kinds) <= set(CHANGE_KINDS) and len(kinds) >= 4
    for variant in data.variants:
        script = eai_material.programs()[variant.program_id].script
        assert re.sub(r"\((\d+)\.(\d+)\)", r"(\2)", script[variant.expected_failure.step]) == variant.expected_failure.action
        assert str(variant.subject) in variant.changes.model_dump_json()
        assert str(variant.subject) in variant.description


def test_the_reference_replanner_repairs_at_least_99_percent_of_the_variants(eai_env: GraphTasksEnv) -> None:
    from tests.agent.runs import runtime

    variants = [t for t in eai_env.tasks() if t.info["variant"] == "changed"]
    repaired = 0
    through_router = runtime("virtualhome", environment=eai_env, env_options={"suite": "eai"}, pipelines=["ra"])
    for task in variants:
        record = through_router.run(("ra", "reference", task.task_id, 0))
        assert record.replans, task.task_id
        repaired += record.success
    assert repaired >= 0.99 * len(variants)


def test_the_variants_file_is_sourced_and_seeded() -> None:
    data = load_variants()
    assert data.version == "eai_chaos_v1" and data.source["package"] == "eai-eval==1.0.5"
    assert {v.program_id for v in data.variants} <= {t.graph for t in EaiSource(with_variants=False).tasks()}
