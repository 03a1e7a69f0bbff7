"""The plan parser: formats models really emit, and the errors it must raise instead of guessing."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.errors import PlanError, UsageError

TT = load_action_schema("tabletop")
OBJECTS = ("cyan block", "gray block", "red bowl")
PLAN = Plan.of(
    [
        Action.of("locate", "cyan block"),
        Action.of("pick", "cyan block"),
        Action.of("locate", "red bowl"),
        Action.of("place", "red bowl"),
        Action.of("done"),
    ]
)


@pytest.mark.parametrize(
    "text",
    [
        "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]",
        "[\"locate('cyan block')\", \"pick('cyan block')\", \"locate('red bowl')\", \"place('red bowl')\", \"done()\"]",
        '["locate(\\"cyan block\\")", "pick(\\"cyan block\\")", "locate(\\"red bowl\\")", "place(\\"red bowl\\")", "done()"]',
        "1. locate(cyan block)\n2. pick(cyan block)\n3. locate(red bowl)\n4. place(red bowl)\n5. done()",
        "Step 1: Locate('Cyan Block')\nStep 2: Pick('cyan  block')\nStep 3: LOCATE('red bowl')\nStep 4: place_on_top_of('red bowl')\nStep 5: done",
        "* locate(‘cyan block’)\n* pick(“cyan block”)\n* locate('red bowl')\n* place(target='red bowl')\n* done()",
        '[{"action": "locate", "args": ["cyan block"]}, {"action": "pick", "object": "cyan block"},'
        ' {"action": "locate", "args": "red bowl"}, {"name": "place", "arguments": ["red bowl"]}, {"action": "done"}]',
        "Here is the new plan:\n```python\nplan = [\n    locate('cyan block'),  # it fell\n    pick('cyan block'),\n"
        "    locate('red bowl'),\n    place('red bowl'),\n    done(),\n]\n```\nThis should work.",
        "Old plan: [locate('gray block'), done()]\nNew plan: [locate('cyan block'), pick('cyan block'), "
        "locate('red bowl'), place('red bowl'), done()]",
        "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]\n"
        "Note: pick('cyan block') only works after locate('cyan block').",
        "locate(the cyan block) -> pick(cyan block) -> locate(red bowl) -> place(red bowl) -> done()",
        "[locate(\u200b'cyan block'), pick('cyan block'\u200f), locate('red bowl'), place('red bowl'), done()]",
    ],
)
def test_tolerant_in_what_it_reads(text: str) -> None:
    assert parse_plan(text, TT, OBJECTS) == PLAN


@pytest.mark.parametrize(
    "text,step,fragment",
    [
        ("", None, "empty plan"),
        ("I cannot help with that.", None, "empty plan"),
        ("[grab('cyan block'), done()]", 0, "unknown action 'grab'"),
        ("[pick('cyan block'), drop('cyan block'), done()]", 1, "unknown action 'drop'"),
        ("[pikc('cyan block'), done()]", 0, "did you mean 'pick'?"),
        ("[place('cyan block', 'red bowl'), done()]", 0, "place takes 1 argument(s)"),
        ("[pick(), done()]", 0, "pick takes 1 argument(s)"),
        ("[pick('cyan blok'), done()]", 0, "unknown object 'cyan blok'; did you mean 'cyan block'?"),
        ("[locate('cyan block'), pick('cyan block')]", 2, "must end with done()"),
        ("[done(), locate('cyan block'), done()]", 0, "done() must be the last action"),
        ("[locate('cyan block'), pick('cyan block", 1, "unclosed quote"),
        ("[pick('cyan block'\n, done()]", 0, "expected ',' or ')'"),
        ("[рick('cyan block'), done()]", 0, "non-ASCII look-alike"),
        ("pick('cyan block')\x00", None, "control character U+0000"),
        ("[" * 100 + "done()" + "]" * 100, None, "nests brackets"),
        ("x" * 300_000, None, "output too long"),
        ('[{"action": 5, "args": ["cyan block"]}, {"action": "done"}]', 0, "must be a string"),
        ('[{"action": "pick", "args": [3]}, {"action": "done"}]', 0, "must be object names"),
    ],
)
def test_strict_in_what_it_returns(text: str, step: int | None, fragment: str) -> None:
    assert_rejected(text, TT, OBJECTS, step=step, fragment=fragment)


def test_require_end_can_be_switched_off_for_partial_plans() -> None:
    plan = parse_plan("[pick('cyan block')]", TT, OBJECTS, require_end=False)
    assert plan == Plan.of([Action.of("pick", "cyan block")])


def test_mapping_vocabulary_resolves_surface_names_and_rejects_ambiguous_ones() -> None:
    objects = {"microwave": ["microwave (297)", "microwave (300)"], "salmon": "salmon (311)"}
    vh = load_action_schema(__import__("pathlib").Path(__file__).parent / "data" / "virtualhome_like.yaml")
    assert parse_plan("[GRAB] <salmon>", vh, objects) == Plan.of([Action.of("grab", "salmon (311)")])
    assert parse_plan("[OPEN] <microwave> (300)", vh, objects)[0].args == ("microwave (300)",)
    assert parse_plan("open('microwave(297)')", vh, objects)[0].args == ("microwave (297)",)
    with pytest.raises(PlanError, match="ambiguous object 'microwave'"):
        parse_plan("[OPEN] <microwave>", vh, objects)


def test_a_bad_vocabulary_is_the_callers_mistake_not_the_models() -> None:
    with pytest.raises(UsageError):
        parse_plan("done()", TT, ["cyan\nblock"])
    with pytest.raises(UsageError):
        parse_plan("done()", TT, "cyan block")  # type: ignore[arg-type]


def test_parse_is_deterministic() -> None:
    text = "Plan:\n- locate(cyan block)\n- pick(cyan block)\n- locate(red bowl)\n- place(red bowl)\n- done()"
    assert {parse_plan(text, TT, OBJECTS) for _ in range(5)} == {PLAN}


# -- nothing is dropped ----------------------------------------------------------

ISSUE_LIST = (
    "1. locate('cyan block')\n2. pick('cyan block')\n3. {entry}\n4. locate('red bowl')\n"
    "5. place('red bowl')\n6. done()"
)


@pytest.mark.parametrize(
    "text,step,fragment",
    [
        (ISSUE_LIST.format(entry="pause"), 2, "'pause' is not an action"),
        (ISSUE_LIST.replace("3. {entry}", "* [STOP]"), 2, "unknown action 'STOP'"),
        ("locate('cyan block')\npick('cyan block')\nThe gripper is closed.\nlocate('red bowl')\n"
         "place('red bowl')\ndone()", 2, "'The gripper is closed' is not an action"),
        ("[locate('cyan block'), 'pause', pick('cyan block'), done()]", 1, "'pause' is not an action"),
        ("1. wait\n2. locate('cyan block')\n3. done()", 0, "'wait' is not an action"),
        ("1. locate('cyan block')\n2. done()\n3. wait", 2, "'wait' is not an action"),
        ("1. locate('cyan block')\n2. pick('cyan block')\n\nThe block is held now.\n\n"
         "3. locate('red bowl')\n4. place('red bowl')\n5. done()", 2, "'The block is held now' is not an action"),
        ("1. locate('cyan block') - find it again\n2. pick('cyan block')\n3. done()", 1, "'find it again'"),
    ],
)
def test_an_entry_of_the_plan_list_that_is_not_an_action_is_an_error(text: str, step: int, fragment: str) -> None:
    assert_rejected(text, TT, OBJECTS, step=step, fragment=fragment)


def assert_rejected(text: str, schema, objects, *, step: int | None, fragment: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(PlanError) as info:
        parse_plan(text, schema, objects)
    assert fragment in info.value.reason
    assert info.value.step == step


@pytest.mark.parametrize(
    "text",
    [
        "Here is the new plan:\n1. locate('cyan block')\n2. pick('cyan block')\n3. locate('red bowl')\n"
        "4. place('red bowl')\n5. done()\n\nThe block was dropped, so it is located again. Good luck!",
        "Old plan:\n1. locate('gray block')\n2. done()\nNew plan:\n1. locate('cyan block')\n2. pick('cyan block')\n"
        "3. locate('red bowl')\n4. place('red bowl')\n5. done()",
        "I'm done thinking.\n- locate('cyan block')\n- pick('cyan block')\n- locate('red bowl')\n"
        "- place('red bowl')\n- done()\nI'm done.",
    ],
)
def test_prose_outside_the_plan_block_is_still_ignored(text: str) -> None:
    assert parse_plan(text, TT, OBJECTS) == PLAN


# -- plans inside JSON fields -------------------------------------------------------

@pytest.mark.parametrize(
    "text",
    [
        '{"reasoning": "It fell, so pick(\'gray block\') is wrong.", "plan": ["locate(\'cyan block\')", '
        '"pick(\'cyan block\')", "locate(\'red bowl\')", "place(\'red bowl\')", "done()"]}',
        '{"thought": "...", "action": "[locate(\'cyan block\'), pick(\'cyan block\'), locate(\'red bowl\'), '
        'place(\'red bowl\'), done()]"}',
        '```json\n{"steps": "1. locate(\'cyan block\')\\n2. pick(\'cyan block\')\\n3. locate(\'red bowl\')\\n'
        '4. place(\'red bowl\')\\n5. done()"}\n```',
        '{"explanation": "x", "actions": [{"action": "locate", "args": ["cyan block"]}, "pick(\'cyan block\')", '
        '{"name": "locate", "object": "red bowl"}, "place(\'red bowl\')", "done()"]}',
    ],
)
def test_plans_inside_json_string_fields_are_read(text: str) -> None:
    assert parse_plan(text, TT, OBJECTS) == PLAN


def test_a_non_action_in_a_json_plan_field_is_an_error() -> None:
    text = '{"plan": ["locate(\'cyan block\')", "hold on", "done()"]}'
    assert_rejected(text, TT, OBJECTS, step=1, fragment="'hold on' is not an action")


# -- VirtualHome script lines --------------------------------------------------------

VH = load_action_schema("virtualhome")
VH_OBJECTS = {"book": "book (105)", "dining_room (201)": "dining_room (201)", "chair (356)": "chair (356)"}


@pytest.mark.parametrize(
    "text,plan",
    [
        ("[WALK] <dining_room> (1.201)\n[FIND] <chair> (1.356)\n[SIT] <chair> (1.356)\n[STANDUP]",
         [("walk", "dining_room (201)"), ("find", "chair (356)"), ("sit", "chair (356)"), ("standup",)]),
        ("[walk] <book> (105)", [("walk", "book (105)")]),
        ('{"reasoning": "the book is on the table", "action": "[walk] <book> (105)"}', [("walk", "book (105)")]),
        ('{"next_action": "[SLEEP]"}', [("sleep",)]),
        ("[WALK] <chair> ( 1 . 356 )\n[SLEEP]", [("walk", "chair (356)"), ("sleep",)]),
    ],
)
def test_virtualhome_lines_with_both_id_forms_and_bare_verbs(text: str, plan: list[tuple[str, ...]]) -> None:
    assert parse_plan(text, VH, VH_OBJECTS) == Plan.of([Action.of(*step) for step in plan])


@pytest.mark.parametrize(
    "text,step,fragment",
    [
        ("[WALK] <chair> (1.356)\n[FLY]\n[SIT] <chair> (1.356)", 1, "unknown action 'FLY'"),
        ("[WALK] <kitchen> (1.999)", 0, "no object has the id 999"),
        ("[WALK] <kitchen> (1.201)", 0, "the id 201 is 'dining_room (201)'"),
        ("[WALK] <chair> (1.2.3)", 0, "cannot read the id '(1.2.3)'"),
        ("[TURNTOO] <chair> (356)", 0, "did you mean 'turnto'?"),
    ],
)
def test_virtualhome_errors_name_the_step_and_the_id(text: str, step: int, fragment: str) -> None:
    assert_rejected(text, VH, VH_OBJECTS, step=step, fragment=fragment)


def test_suggestions_only_when_genuinely_close() -> None:
    from lera_flow.action_schemas.action_schema import ActionSchema

    # the schema TURNTO once met: switchon with the alias turn_on, two edits away from turnto
    schema = ActionSchema.model_validate({
        "name": "household",
        "actions": {
            "walk": {"description": "walk", "args": {"obj": "object"}},
            "switchon": {"description": "switch on", "args": {"obj": "object"}, "aliases": ["switch_on", "turn_on"]},
        },
    })
    with pytest.raises(PlanError) as info:
        parse_plan("[TURNTO] <chair> (356)", schema, {"chair (356)": "chair (356)"})
    assert "did you mean" not in info.value.reason and "available: walk, switchon" in info.value.reason
    with pytest.raises(PlanError) as info:
        parse_plan("[SWITCHNO] <chair> (356)", schema, {"chair (356)": "chair (356)"})
    assert "did you mean 'switchon'?" in info.value.reason


@pytest.mark.parametrize(
    "text,plan",
    [
        # eai-eval's action-sequencing answer: keys are actions, in order, repeated keys kept
        ('{\n  "WALK": ["dining_room", 201],\n  "FIND": ["chair", "356"],\n  "WALK": ["book", 105],\n'
         '  "STANDUP": []\n}',
         [("walk", "dining_room (201)"), ("find", "chair (356)"), ("walk", "book (105)"), ("standup",)]),
        ('Output:\n```json\n{"reasoning": "The book lies on the table.", "action": "[walk] <book> (105)"}\n```',
         [("walk", "book (105)")]),
        ('{"thought": "sit first", "plan": ["[FIND] <chair> (1.356)", "[SIT] <chair> (1.356)"]}',
         [("find", "chair (356)"), ("sit", "chair (356)")]),
        ('{"next_action": {"action": "walk", "args": ["<book> (105)"]}}', [("walk", "book (105)")]),
    ],
    ids=["eai action-keyed", "reasoning and action", "thought and plan list", "next_action object"],
)
def test_answers_shaped_like_real_agent_outputs_parse(text: str, plan: list[tuple[str, ...]]) -> None:
    assert parse_plan(text, VH, VH_OBJECTS) == Plan.of([Action.of(*step) for step in plan])
