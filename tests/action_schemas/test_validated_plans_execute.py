"""Every plan the validator accepts runs in the tabletop simulator without raising (issue 6).

Impossible actions (a pick that cannot reach, a place that drops) must come back
as failed ``StepOutcome``s, never as exceptions. Physics is real, so examples
are few; the environment is built once and reset per example.
"""

from __future__ import annotations

from typing import Iterator

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lera_flow.action_schemas.validator import validate_plan
from lera_flow.envs.base import StepOutcome
from lera_flow.envs.tabletop.env import TabletopEnv
from lera_flow.envs.tabletop.tasks import TASK_SPECS
from tests.strategies import TABLETOP, valid_plans


@pytest.fixture(scope="module")
def env() -> Iterator[TabletopEnv]:
    environment = TabletopEnv()
    yield environment
    environment.close()


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_validated_plans_never_raise_in_the_simulator(env: TabletopEnv, data: st.DataObject) -> None:
    task_id = data.draw(st.sampled_from(sorted(TASK_SPECS)))
    task = env.reset(task_id, data.draw(st.integers(0, 9)))
    _, plan = data.draw(valid_plans(task.objects))
    assert validate_plan(plan, TABLETOP) == []
    for action in plan:
        outcome = env.execute(action)
        assert isinstance(outcome, StepOutcome)
