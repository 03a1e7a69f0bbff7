"""The strict reading: what the official LERa runner accepts, and what it refuses."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from lera_flow.action_schemas.parser import parse_plan, read_plan
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.render import render_plan
from lera_flow.action_schemas.strict import parse_strict
from lera_flow.errors import PlanError
from tests.strategies import TABLETOP, parseable_plans

OBJECTS = ("cyan block", "gray block", "red bowl")
PLAN = Plan.of([Action.of("locate", "cyan block"), Action.of("pick", "cyan block"),
                Action.of("locate", "red bowl"), Action.of("place", "red bowl"), Action.of("done")])


@pytest.mark.parametrize(
    "text",
    [
        "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place_on_top_of('red bowl'), done()]",
        "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]\n",
        "  locate('cyan block'), pick('cyan block'), locate('red bowl'), place_on_top_of('red bowl'), done()",
        "['locate('cyan block')', 'pick('cyan block')', 'locate('red bowl')', 'place('red bowl')', 'done()']",
        '["locate(\'cyan block\')", "pick(\'cyan block\')", "locate(\'red bowl\')", "place(\'red bowl\')", "done()"]',
    ],
    ids=["official answer", "trailing newline", "no brackets", "quoted items", "json strings"],
)
def test_the_official_answer_format_is_read(text: str) -> None:
    assert parse_strict(text, TABLETOP, OBJECTS) == PLAN


def test_like_the_official_runner_it_demands_no_done_and_any_action_on_any_object() -> None:
    assert parse_strict("[locate('cyan block')]", TABLETOP, OBJECTS) == Plan.of([Action.of("locate", "cyan block")])
    assert parse_strict("[pick('red bowl'), done()]", TABLETOP, OBJECTS)[0] == Action.of("pick", "red bowl")


@pytest.mark.parametrize(
    "text,step,item",
    [
        ("```python\n[locate('cyan block'), done()]\n```", 0, "```python\n[locate('cyan block')"),
        ("New plan: [locate('cyan block'), done()]", 0, "New plan: [locate('cyan block')"),
        ("1. locate('cyan block')\n2. done()", 0, "1. locate('cyan block')\n2. done()"),
        ("[locate(\"cyan block\"), done()]", 0, 'locate("cyan block")'),
        ("[locate('cyan block'),done()]", 0, "locate('cyan block'),done()"),
        ("[locate('cyan block'), Pick('cyan block'), done()]", 1, "Pick('cyan block')"),
        ("[locate('cyan block'), pick('the cyan block'), done()]", 1, "pick('the cyan block')"),
        ("[locate('cyan block'), find('cyan block'), done()]", 1, "find('cyan block')"),
        ("[locate('cyan block'), done()] This should work.", 1, "done()] This should work."),
        ("", 0, ""),
        ("I'm sorry, I can't assist with that.", 0, "I'm sorry"),
    ],
    ids=["fence", "heading", "numbered lines", "double quotes", "no space after comma", "capital letter",
         "article", "alias other than place_on_top_of", "prose after", "empty", "refusal"],
)
def test_what_the_official_runner_refuses_is_refused(text: str, step: int, item: str) -> None:
    with pytest.raises(PlanError) as info:
        parse_strict(text, TABLETOP, OBJECTS)
    assert info.value.step == step
    assert info.value.reason.startswith(f"{item!r} is not one of the available actions")


@settings(max_examples=200, deadline=None)
@given(parseable_plans())
def test_every_canonically_rendered_plan_reads_the_same_both_ways(drawn: tuple[tuple[str, ...], Plan]) -> None:
    objects, plan = drawn
    text = render_plan(plan)
    if any("'" in a or "\\" in a or ", " in a for action in plan for a in action.args):
        return  # the official split and quote stripping cannot carry such names
    assert read_plan(text, TABLETOP, objects, "strict") == parse_plan(text, TABLETOP, objects) == plan
