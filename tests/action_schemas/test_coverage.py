"""Nothing action-like is left out of a parsed plan: fragments and conditionals are refused."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.errors import PlanError
from tests.strategies import TABLETOP, answers_with_insertions, parseable_plans

VH = load_action_schema("virtualhome")
KITCHEN = {"kitchen": "kitchen (11)", "salmon": "salmon (311)", "fridge": "fridge (305)",
           "milk": "milk (2001)", "table": "kitchentable (123)", "kitchentable": "kitchentable (123)"}
OBJECTS = ("cyan block", "gray block", "red bowl")

# A ProgPrompt-style program: asserts with else branches between the steps (written for
# these tests, shaped like the programs such agents print).
MILK_PROGRAM = """def put_the_milk_in_the_fridge():
    # 1: walk to the kitchen
    walk('kitchen')
    # 2: find the milk
    assert('close' to 'milk')
        else: find('milk')
    grab('milk')
    # 3: open the fridge and put the milk inside
    assert('close' to 'fridge')
        else: walk('fridge')
    assert('fridge' is 'closed')
        else: close('fridge')
    open('fridge')
    putin('milk', 'fridge')
    close('fridge')
"""


def refusal(text: str, schema=TABLETOP, objects=OBJECTS) -> str:  # type: ignore[no-untyped-def]
    with pytest.raises(PlanError) as info:
        parse_plan(text, schema, objects)
    return info.value.reason


def test_an_assert_else_program_is_refused_at_its_first_conditional() -> None:
    reason = refusal(MILK_PROGRAM, VH, KITCHEN)
    assert reason.startswith("line 5 of the answer is a conditional")
    assert "assert('close' to 'milk')" in reason


def test_the_else_lines_alone_still_refuse_the_program() -> None:
    without_asserts = "\n".join(line for line in MILK_PROGRAM.splitlines() if "assert" not in line)
    reason = refusal(without_asserts, VH, KITCHEN)
    assert "is a conditional ('else: find('milk')')" in reason.replace('"', "'")


@pytest.mark.parametrize("branch", ["if not holding('milk'):\n    grab('milk')", "elif 'milk' in hand:\n    grab('milk')",
                                    "2. else: grab('milk')"])
def test_if_and_elif_branches_are_conditionals_too(branch: str) -> None:
    text = f"1. walk('kitchen')\n{branch}\n3. walk('fridge')"
    assert "is a conditional" in refusal(text, VH, KITCHEN)


def test_prose_that_starts_with_if_is_not_a_conditional() -> None:
    text = "If the block falls again, the robot must locate it first.\n" \
           "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
    assert len(parse_plan(text, TABLETOP, OBJECTS)) == 5


def test_prose_steps_before_a_last_line_of_actions_are_not_dropped() -> None:
    text = ("Step one: locate('cyan block'). Step two: pick('cyan block').\n"
            "Then locate('red bowl'), place('red bowl'), done()")
    reason = refusal(text)
    assert reason.startswith('line 1 of the answer was not read: "Step one: locate(')


def test_a_second_list_after_a_heading_is_not_a_silent_choice() -> None:
    text = ("1. locate('cyan block')\n2. pick('cyan block')\n\nFinally:\n"
            "1. locate('red bowl')\n2. place('red bowl')\n3. done()")
    assert refusal(text).startswith("line 1 of the answer was not read: \"1. locate('cyan block')\"")


def test_the_old_plan_and_actions_inside_sentences_may_be_left_out() -> None:
    text = ("Previous plan:\n1. locate('gray block')\n2. done()\n\n"
            "Because pick('cyan block') failed, the block must be located again.\n"
            "New plan: [locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]")
    assert parse_plan(text, TABLETOP, OBJECTS)[0] == Action.of("locate", "cyan block")


def test_a_heading_sentence_that_quotes_the_failed_call_is_prose() -> None:
    text = ("Since place('red bowl') failed, the robot has to start over with the block:\n"
            "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]")
    assert len(parse_plan(text, TABLETOP, OBJECTS)) == 5


# -- names-only arguments of multi-argument steps -------------------------------

EAI_OBJECTS = {"food_cheese": "food_cheese (50)", "freezer": "freezer (60)", "kitchen": "kitchen (11)",
               "cup": ("cup (7)", "cup (8)")}


@pytest.mark.parametrize(
    "text",
    [
        '{"WALK": ["kitchen"], "PUTIN": ["food_cheese", "freezer"]}',
        '{"WALK": ["kitchen", 11], "PUTIN": ["food_cheese", 50, "freezer"]}',
        "[WALK] <kitchen>\n[PUTIN] <food_cheese> <freezer>",
        '{"WALK": "kitchen", "PUTIN": ["food_cheese", "freezer (60)"]}',
    ],
    ids=["names only", "ids on some", "script lines", "a name with its id in one string"],
)
def test_two_argument_steps_with_names_only_are_grounded_in_the_scene(text: str) -> None:
    plan = parse_plan(text, VH, EAI_OBJECTS)
    assert plan == Plan.of([Action.of("walk", "kitchen (11)"), Action.of("putin", "food_cheese (50)", "freezer (60)")])


def test_a_names_only_step_keeps_the_ambiguity_error() -> None:
    reason = refusal('{"PUTIN": ["cup", "freezer"]}', VH, EAI_OBJECTS)
    assert "ambiguous object 'cup'" in reason and "'cup (7)' or 'cup (8)'" in reason


# -- the property: every action the answer writes out is read, or the answer is refused --

@settings(max_examples=300, deadline=None)
@given(st.data())
def test_no_action_line_is_ever_silently_dropped(data: st.DataObject) -> None:
    objects, plan = data.draw(parseable_plans())
    text, written = data.draw(answers_with_insertions(plan))
    try:
        parsed = parse_plan(text, TABLETOP, objects)
    except PlanError:
        return
    assert written <= set(parsed.actions), (text, str(parsed))
