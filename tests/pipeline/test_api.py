"""``lera_flow.replan``: the robot integrator's one call."""

from __future__ import annotations

from pathlib import Path

import pytest

import lera_flow
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.errors import AuthenticationError, PlanError, UsageError
from lera_flow.pipeline.api import objects_in, replan_inputs, replan_result
from lera_flow.pipeline.examples import example_image
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.pipeline.test_runner import EXPECTED, GOOD_PLAN, HINTS, vlm_reply

PLAN_TEXT = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
OBJECTS = ("cyan block", "gray block", "red bowl")


def test_replan_against_an_openai_compatible_server(fake_openai: FakeOpenAIServer, tmp_path: Path) -> None:
    fake_openai.set_default(vlm_reply)
    image_file = tmp_path / "frame.png"
    image_file.write_bytes(example_image().png)
    plan = lera_flow.replan(
        instruction="put the cyan block in the red bowl",
        image=image_file,
        plan=PLAN_TEXT,
        failed_action="place('red bowl')",
        pipeline="lera",
        model="openai/fake-vlm",
        api_base=fake_openai.url,
        api_key="sk-api",
        objects=OBJECTS,
    )
    assert plan == EXPECTED
    assert len(fake_openai.chat_requests) == 3
    look_text = fake_openai.chat_requests[0].all_text()
    assert "place('red bowl')" in look_text
    assert fake_openai.chat_requests[0].image_urls()


def test_replan_accepts_plan_values_and_image_bytes() -> None:
    plan = lera_flow.replan(
        instruction="put the cyan block in the red bowl",
        image=example_image().png,
        plan=EXPECTED,
        executed=Plan.of(EXPECTED.actions[:3]),
        model="reference",
        hints=HINTS.model_dump(),
    )
    assert plan == EXPECTED


def test_failed_action_and_executed_defaults() -> None:
    schema = load_action_schema("tabletop")
    inputs = replan_inputs(instruction="x", plan=PLAN_TEXT, failed_action="place('red bowl')", schema=schema)
    assert inputs.failed_action == Action.of("place", "red bowl")
    assert len(inputs.executed_actions) == 3 and len(inputs.remaining_plan) == 2
    assert inputs.objects == ("cyan block", "red bowl")
    after = replan_inputs(instruction="x", plan=PLAN_TEXT, executed="locate('cyan block')", schema=schema)
    assert after.failed_action == Action.of("pick", "cyan block")
    with pytest.raises(UsageError, match="not in the plan"):
        replan_inputs(instruction="x", plan=PLAN_TEXT, failed_action="pick('red bowl')", schema=schema)


def test_failures_raise_from_replan_but_not_from_replan_result(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default("I am not sure what to do.")
    kwargs = dict(instruction="put the cyan block in the red bowl", plan=PLAN_TEXT, pipeline="ra",
                  model="openai/fake-vlm", api_base=fake_openai.url, api_key="k", retries=0, cache_mode="off")
    with pytest.raises(PlanError):
        lera_flow.replan(**kwargs)  # type: ignore[arg-type]
    result = replan_result(**kwargs)  # type: ignore[arg-type]
    assert result.failure is not None and result.failure.kind == "invalid_plan"
    fake_openai.set_default(FakeReply.unauthorized())
    with pytest.raises(AuthenticationError):
        lera_flow.replan(**kwargs)  # type: ignore[arg-type]


def test_reference_without_hints_says_what_is_missing() -> None:
    with pytest.raises(UsageError, match="privileged state"):
        lera_flow.replan(instruction="x", plan=GOOD_PLAN, model="reference", pipeline="ra")


def test_objects_in_plan_text() -> None:
    assert objects_in("pick('a b'), place(\"c\"), pick('a b')") == ("a b", "c")


def test_image_pipelines_need_an_image() -> None:
    with pytest.raises(UsageError, match="--image"):
        lera_flow.replan(instruction="x", plan=GOOD_PLAN, model="reference", pipeline="lera", hints=HINTS)
