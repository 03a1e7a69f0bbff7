"""The VirtualHome schema's preconditions agree with the simulator on the real material.

Started from the facts of each task's start graph (``lera_flow.envs.virtualhome.facts``),
the symbolic check accepts every shipped script the simulator runs, and on ChaOS variants
it never objects before the step where the simulator fails; for the state changes it
objects exactly there.
"""

from __future__ import annotations

import collections

import pytest

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.action_schemas.validator import validate_plan
from lera_flow.envs.virtualhome.facts import STATE_PREDICATES
from tests.envs.virtualhome.conftest import SkipRun

EXACT_KINDS = {"switched_on", "unplugged", "inside_closed_container"}
"""Changes whose failing step the symbolic check sees exactly (a moved object may look reachable)."""


def test_no_script_the_simulator_runs_is_rejected(eai_runs: dict[int, SkipRun]) -> None:
    checked = 0
    for run in eai_runs.values():
        if run.task.info["variant"] == "original":
            assert all(o.success for o in run.outcomes)
            assert run.violations == (), (run.task.info["program_id"], run.violations[0].message)
            checked += 1
    assert checked == 337


def test_on_variants_it_objects_where_the_simulator_fails_and_never_before(eai_runs: dict[int, SkipRun]) -> None:
    seen: collections.Counter[str] = collections.Counter()
    for run in eai_runs.values():
        kind = run.task.info["change_kind"]
        if kind is None:
            continue
        step = run.task.info["expected_failure_step"]
        first = run.violations[0].step if run.violations else None
        assert first is None or first >= step, (run.task.task_id, run.violations[0].message)
        if kind in EXACT_KINDS:
            assert first == step, (run.task.task_id, kind)
            seen[kind] += 1
    assert set(seen) == EXACT_KINDS


def test_the_facts_of_a_start_graph(eai_env) -> None:  # type: ignore[no-untyped-def]
    task = next(t for t in eai_env.tasks() if t.info["program_id"] == "1004_2")
    eai_env.reset(task.task_id, 0)
    facts = eai_env.symbolic_facts()
    assert ("has", "freezer (289)", "CAN_OPEN") in facts
    assert ("is_a", "food_food (1000)", "food_food") in facts
    assert {("hand_free", "left"), ("hand_free", "right")} <= facts
    assert any(f[0] == "agent_in" for f in facts) and any(f[0] == "in_room" for f in facts)
    assert {f[0] for f in facts} >= {"closed", "plugged_in", "near", "on"}
    assert set(STATE_PREDICATES.values()) >= {f[0] for f in facts if len(f) == 2 and f[0] in ("open", "closed")}


@pytest.mark.parametrize(
    "steps,rule",
    [
        ([("grab", "food_food (1000)")], "reachable(obj)"),
        ([("walk", "food_food (1000)"), ("putin", "food_food (1000)", "freezer (289)")], "holding(obj)"),
        ([("walk", "freezer (289)"), ("sit", "freezer (289)")], "has(obj, 'SITTABLE')"),
    ],
)
def test_it_objects_to_steps_the_simulator_refuses(eai_env, steps, rule) -> None:  # type: ignore[no-untyped-def]
    task = next(t for t in eai_env.tasks() if t.info["program_id"] == "1004_2")
    eai_env.reset(task.task_id, 0)
    plan = Plan.of([Action.of(*s) for s in steps])
    found = validate_plan(plan, load_action_schema("virtualhome"), facts=eai_env.symbolic_facts())
    assert found and found[0].step == len(steps) - 1 and found[0].predicate == rule
    for action in plan.actions[:-1]:
        assert eai_env.execute(action).success
    assert not eai_env.execute(plan.actions[-1]).success
