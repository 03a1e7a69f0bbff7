"""Wires: reference syntax, which kinds fit which slots, and variables for the runner."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.plan import Plan
from lera_flow.pipeline.examples import example_inputs
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.pipeline.wiring import Ref, accepts, agent_values, parse_ref, stage_variables


@pytest.mark.parametrize(
    "text,ref",
    [
        ("input.image", Ref("input", "image")),
        ("look.output", Ref("stage", "look")),
        ("look.out", None),
        ("input.", None),
        ("a.b.output", None),
        ("plain", None),
    ],
)
def test_parse_ref(text: str, ref: Ref | None) -> None:
    assert parse_ref(text) == ref


@pytest.mark.parametrize(
    "slot,value,ok",
    [
        ("text", "text", True), ("text", "plan", True), ("text", "action", True),
        ("text", "image", False), ("plan", "text", False), ("plan", "plan", True),
        ("action", "plan", False), ("image", "images", False), ("images", "images", True),
        ("image", "text", False),
    ],
)
def test_kind_rules(slot: str, value: str, ok: bool) -> None:
    assert accepts(slot, value) is ok  # type: ignore[arg-type]


def test_stage_variables_follow_the_wiring() -> None:
    pipeline = load_pipeline("lera")
    replan = pipeline.stages[-1]
    agent = agent_values(example_inputs(), available_actions="A", key_facts="K", examples="E")
    variables = stage_variables(replan, agent, {"look": "L", "explain": "EXPLAINED"})
    assert variables["explanation"] == "EXPLAINED"
    assert variables["available_actions"] == "A"
    assert isinstance(variables["plan"], Plan)
    assert set(variables) == set(replan.node.inputs)


def test_agent_values_cover_every_pipeline_input() -> None:
    from lera_flow.pipeline.pipeline_spec import AGENT_INPUTS

    assert set(agent_values(example_inputs())) == set(AGENT_INPUTS)
