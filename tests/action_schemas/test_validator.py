"""The symbolic validator: preconditions, effects, argument types and the final done()."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.plan import Plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.action_schemas.validator import validate_plan
from lera_flow.errors import UsageError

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
    from lera_flow.action_schemas.plan import Action

    plan = Plan.of([Action.of("fly", "cyan block"), Action.of("pick"), Action.of("done")])
    assert [(v.step, v.rule) for v in validate_plan(plan, TT)] == [(0, "unknown-action"), (1, "arity")]


DERIVED_SCHEMA = {
    "name": "derived",
    "predicates": {
        "close": {"args": 1},
        "on": {"args": 2},
        "inside": {"args": 2},
        "closed": {"args": 1},
        "held": {"args": 1},
        "reachable": {"args": 1, "params": ["x"], "holds_if": ["close(x)", "close(?y), on(x, ?y)"],
                      "when_false": "not close to {0}"},
        "enclosed": {"args": 1, "params": ["x"], "holds_if": ["inside(x, ?c), closed(?c)"],
                     "when_true": "{0} is shut in"},
    },
    "actions": {
        "walk": {"description": "w", "args": {"obj": "object"}, "deletes": ["close(*)"],
                 "adds": ["close(obj)", "close(?x) for inside(?x, obj)"]},
        "grab": {"description": "g", "args": {"obj": "object"}, "requires": ["reachable(obj)", "not enclosed(obj)"],
                 "deletes": ["on(obj, *)", "inside(obj, *)"], "adds": ["held(obj)"]},
        "open": {"description": "o", "args": {"obj": "object"}, "requires": ["reachable(obj)"],
                 "deletes": ["closed(obj)"]},
    },
}


def _derived(text: str, facts: list[str]) -> list[tuple[int, str | None, str]]:
    from lera_flow.action_schemas.action_schema import ActionSchema

    schema = ActionSchema.model_validate(DERIVED_SCHEMA)
    objects = ["cup", "table", "box", "pen"]
    plan = parse_plan(text, schema, objects)
    return [(v.step, v.predicate, v.message) for v in validate_plan(plan, schema, facts=facts)]


def test_derived_predicates_search_their_alternatives() -> None:
    start = ["on('cup', 'table')", "inside('pen', 'box')", "closed('box')"]
    assert _derived("[walk('table'), grab('cup')]", start) == []  # close to what it stands on
    assert _derived("[walk('box'), open('box'), grab('pen')]", start) == []  # for-effect: close to the contents
    found = _derived("[walk('box'), grab('pen')]", start)
    assert found == [(1, "not enclosed(obj)", "step 2 grab('pen'): 'pen' is shut in")]
    assert _derived("[grab('cup')]", start) == [(0, "reachable(obj)", "step 1 grab('cup'): not close to 'cup'")]


def test_derived_predicates_are_checked_when_the_schema_loads() -> None:
    from lera_flow.action_schemas.action_schema import ActionSchema

    bad_add = {**DERIVED_SCHEMA, "actions": {**DERIVED_SCHEMA["actions"],
               "poke": {"description": "p", "args": {"obj": "object"}, "adds": ["reachable(obj)"]}}}
    with pytest.raises(ValueError, match="derived"):
        ActionSchema.model_validate(bad_add)
    loose = {**DERIVED_SCHEMA, "actions": {**DERIVED_SCHEMA["actions"],
             "poke": {"description": "p", "args": {"obj": "object"}, "requires": ["reachable(*)"]}}}
    with pytest.raises(ValueError, match="needs bound arguments"):
        ActionSchema.model_validate(loose)
    cycle = {**DERIVED_SCHEMA, "predicates": {**DERIVED_SCHEMA["predicates"],
             "a": {"args": 1, "params": ["x"], "holds_if": ["b(x)"]},
             "b": {"args": 1, "params": ["x"], "holds_if": ["a(x)"]}}}
    with pytest.raises(ValueError, match="depends on itself"):
        ActionSchema.model_validate(cycle)
