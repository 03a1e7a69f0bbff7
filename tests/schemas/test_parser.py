"""The plan parser: formats models really emit, and the errors it must raise instead of guessing."""

from __future__ import annotations

import pytest

from lera_flow.errors import PlanError, UsageError
from lera_flow.schemas.action_schema import load_action_schema
from lera_flow.schemas.parser import parse_plan
from lera_flow.schemas.plan import Action, Plan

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
    with pytest.raises(PlanError) as info:
        parse_plan(text, TT, OBJECTS)
    assert fragment in info.value.reason
    assert info.value.step == step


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
