"""The symbolic validator: preconditions, effects, argument types and the final done()."""

from __future__ import annotations

import pytest

from lera_flow.errors import UsageError
from lera_flow.schemas.action_schema import load_action_schema
from lera_flow.schemas.parser import parse_plan
from lera_flow.schemas.plan import Plan
from lera_flow.schemas.validator import validate_plan

TT = load_action_schema("tabletop")
OBJECTS = ("cyan block", "brown block", "red bowl")


def _plan(text: str) -> Plan:
    return parse_plan(text, TT, OBJECTS, require_end=False)


def _found(text: str, **state) -> list[tuple[int, str, str | None]]:  # type: ignore[no-untyped-def]
    return [(v.step, v.rule, v.predicate) for v in validate_plan(_plan(text), TT, **state)]


def test_a_ground_truth_plan_has_no_violations() -> None:
    text = (
        "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'),"
        " locate('brown block'), pick('brown block'), locate('cyan block'), place('cyan block'), done()]"
    )
    assert validate_plan(_plan(text), TT) == []


@pytest.mark.parametrize(
    "text,expected",
    [
        ("[pick('cyan block'), locate('red bowl'), place('red bowl'), done()]", [(0, "precondition", "located(obj)")]),
        ("[locate('cyan block'), pick('cyan block'), place('red bowl'), done()]", [(2, "precondition", "located(target)")]),
        ("[locate('red bowl'), place('red bowl'), done()]", [(1, "precondition", "holding(?held)")]),
        (
            "[locate('cyan block'), pick('cyan block'), locate('brown block'), pick('brown block'), done()]",
            [(3, "precondition", "hand_empty")],
        ),
        ("[locate('cyan block'), pick('cyan block'), place('cyan block'), done()]", [(2, "precondition", "not holding(target)")]),
        ("[locate('red bowl'), pick('red bowl'), done()]", [(1, "domain", None)]),
        ("[locate('cyan block')]", [(1, "ends-with", None)]),
        ("[done(), locate('cyan block'), done()]", [(0, "end-not-last", None)]),
    ],
)
def test_each_rule_is_found_once_at_its_step(text: str, expected: list[tuple[int, str, str | None]]) -> None:
    assert _found(text) == expected


def test_a_moved_block_must_be_located_again() -> None:
    text = (
        "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'),"
        " locate('brown block'), pick('brown block'), place('cyan block'), done()]"
    )
    violations = validate_plan(_plan(text), TT)
    assert [(v.step, v.predicate) for v in violations] == [(6, "located(target)")]
    assert "'cyan block' has not been located since it last moved" in violations[0].message


def test_start_state_shortcuts() -> None:
    text = "[locate('red bowl'), place('red bowl'), done()]"
    assert _found(text, holding="cyan block") == []
    assert _found("[pick('cyan block'), done()]", located=["cyan block"]) == []
    assert _found("[pick('cyan block'), done()]", located=["cyan block"], holding="brown block") == [
        (0, "precondition", "hand_empty")
    ]
    assert _found("[locate('red bowl'), place('red bowl'), done()]", facts=["hand_empty", "holding('brown block')"]) == []


def test_messages_say_what_to_do() -> None:
    (violation,) = validate_plan(_plan("[locate('red bowl'), place('red bowl'), done()]"), TT)
    assert violation.action == "place('red bowl')"
    assert violation.message.startswith("step 2 place('red bowl'): the gripper is empty")


def test_empty_plan_and_bad_facts() -> None:
    assert [v.rule for v in validate_plan(Plan(), TT)] == ["empty", "ends-with"]
    with pytest.raises(UsageError):
        validate_plan(Plan(), TT, facts=["holding(cyan block)"])


def test_unknown_actions_and_arity_in_hand_built_plans() -> None:
    from lera_flow.schemas.plan import Action

    plan = Plan.of([Action.of("fly", "cyan block"), Action.of("pick"), Action.of("done")])
    assert [(v.step, v.rule) for v in validate_plan(plan, TT)] == [(0, "unknown-action"), (1, "arity")]
