"""The validator accepts the tabletop ground truth and every reference plan from any reachable state.

Issue 6: the privileged ``reference`` replanner (``lera_flow.envs.tabletop.planner``
plus the environment's move-to-plan step) must never emit a plan that the
symbolic validator rejects, whatever the drops left on the table.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.plan import Plan
from lera_flow.action_schemas.render import render_action
from lera_flow.action_schemas.validator import validate_plan
from lera_flow.envs.tabletop.hints import moves_to_plan
from lera_flow.envs.tabletop.planner import SymbolicState, plan_moves
from lera_flow.envs.tabletop.tasks import TASK_SPECS, ground_truth_plan
from tests.strategies import TABLETOP, block_states


@pytest.mark.parametrize("task_id", sorted(TASK_SPECS))
def test_each_task_ground_truth_plan_is_valid(task_id: int) -> None:
    spec = TASK_SPECS[task_id]
    plan = ground_truth_plan(spec.moves)
    assert validate_plan(plan, TABLETOP) == []


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_reference_plans_from_reachable_states_are_valid(data: st.DataObject) -> None:
    spec = TASK_SPECS[data.draw(st.sampled_from(sorted(TASK_SPECS)))]
    blocks = tuple(f"{c} block" for c in spec.blocks)
    bowls = tuple(f"{c} bowl" for c in spec.bowls)
    supports, held = data.draw(block_states(blocks, bowls))
    moves = plan_moves(SymbolicState(supports=supports, held=held), spec.goals, blocks, bowls)
    if moves is None:  # no solution within the search budget: the reference says so itself
        return
    plan = Plan.of(moves_to_plan(moves))
    assert validate_plan(plan, TABLETOP, holding=held) == []
    # and it survives the trip through the Replan output format the reference uses
    text = "\n".join(render_action(a) for a in plan)
    assert parse_plan(text, TABLETOP, spec.objects) == plan
