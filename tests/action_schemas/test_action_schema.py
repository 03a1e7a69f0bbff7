"""Action schemas: the shipped tabletop schema, prompt rendering, hashing, and load errors."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from lera_flow.action_schemas.action_schema import ActionSchema
from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.prompting import prompt_texts, render_available_actions, render_examples
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.action_schemas.validator import validate_plan
from lera_flow.errors import ActionSchemaError

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def tabletop() -> ActionSchema:
    return load_action_schema("tabletop")


def test_tabletop_has_the_paper_actions_and_ends_with_done(tabletop: ActionSchema) -> None:
    assert list(tabletop.actions) == ["locate", "pick", "place", "done"]
    assert [a.type for a in tabletop.actions["pick"].args] == ["block"]
    assert [a.type for a in tabletop.actions["place"].args] == ["target"]
    assert tabletop.ends_with == "done"
    assert tabletop.action_names["place_on_top_of"] == "place"
    assert tabletop.source is not None and tabletop.source.name == "tabletop.yaml"


def test_argument_types_are_name_rules(tabletop: ActionSchema) -> None:
    assert tabletop.type_matches("block", "cyan block")
    assert not tabletop.type_matches("block", "red bowl")
    assert tabletop.type_matches("target", "red bowl") and tabletop.type_matches("target", "Cyan Block")
    assert tabletop.type_matches("object", "anything at all")
    assert "'* block'" in tabletop.describe_type("block")


def test_available_actions_are_one_line_each_with_signature(tabletop: ActionSchema) -> None:
    lines = render_available_actions(tabletop).splitlines()
    assert len(lines) == 4
    assert lines[1].startswith("- pick(obj: block): ")
    assert lines[3].startswith("- done(): ")
    assert "place_on_top_of" not in render_available_actions(tabletop)  # aliases are input-only


def test_key_facts_and_examples_render_for_prompts(tabletop: ActionSchema) -> None:
    facts = prompt_texts(tabletop)["key_facts"].splitlines()
    assert len(facts) >= 3 and all(f.startswith("- ") for f in facts)
    assert any("drop" in f for f in facts)
    examples = render_examples(tabletop)
    assert examples.count("New plan: [locate(") == len(tabletop.examples) >= 2
    assert "Example 1:\nInstruction: " in examples


def test_every_shipped_example_parses_and_validates(tabletop: ActionSchema) -> None:
    for ex in tabletop.examples:
        plan = parse_plan(ex.new_plan, tabletop, ex.objects)
        assert validate_plan(plan, tabletop, holding=ex.holding, located=ex.located) == []


def test_content_hash_is_stable_and_changes_with_content(tabletop: ActionSchema) -> None:
    again = load_action_schema(tabletop.source)  # type: ignore[arg-type]
    assert again.content_hash() == tabletop.content_hash()
    assert len(tabletop.content_hash()) == 64
    changed = tabletop.model_copy(update={"key_facts": tabletop.key_facts + ("Bowls are heavy.",)})
    assert changed.content_hash() != tabletop.content_hash()


def test_a_second_environment_expresses_its_rules() -> None:
    vh = load_action_schema(DATA / "virtualhome_like.yaml")
    objects = ["kitchen (11)", "microwave (297)", "salmon (311)"]
    plan = parse_plan(
        "[WALK] <salmon> (311)\n[GRAB] <salmon> (311)\n[WALK] <microwave> (297)\n"
        "[OPEN] <microwave> (297)\n[PUTIN] <salmon> (311) <microwave> (297)\n[CLOSE] <microwave> (297)\n"
        "[SWITCHON] <microwave> (297)",
        vh,
        objects,
    )
    assert plan[4].args == ("salmon (311)", "microwave (297)")
    closed = ["free_hand", "closed('microwave (297)')"]
    assert validate_plan(plan, vh, facts=closed) == []
    # the microwave was left open by someone: opening it is now the mistake
    violations = validate_plan(plan, vh, facts=["free_hand"])
    assert [(v.step, v.rule) for v in violations] == [(3, "precondition")]
    assert "already open" in violations[0].message
    # skipping the walk: grabbing something far away
    far = validate_plan(parse_plan("grab('salmon (311)')", vh, objects), vh)
    assert "walk to it first" in far[0].message


def _write(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "broken.yaml"
    path.write_text(textwrap.dedent(body), encoding="utf-8")
    return path


MINIMAL = """\
name: tiny
predicates:
  hand_empty: {}
  holding: {args: 1}
actions:
  pick:
    args: {obj: object}
    description: pick it
    requires: [hand_empty]
    adds: [holding(obj)]
"""


@pytest.mark.parametrize(
    "old,new,line,fragment",
    [
        ("requires: [hand_empty]", "requires: [hand_emty]", 9, "undeclared predicate 'hand_emty'"),
        ("adds: [holding(obj)]", "adds: [holding(thing)]", 10, "'thing' in 'holding(thing)' is not a parameter"),
        ("adds: [holding(obj)]", "adds: ['holding(obj, obj)']", 10, "takes 1 argument(s), got 2"),
        ("adds: [holding(obj)]", "adds: [holding(obj, obj)]", 10, "quote a predicate that contains a comma"),
        ("adds: [holding(obj)]", "adds: [holding(?x)]", 10, "variable ?x is not bound"),
        ("args: {obj: object}", "args: {obj: blok}", 7, "unknown type 'blok'"),
        ("description: pick it", "descripton: pick it", 8, "unknown key 'descripton'"),
        ("    adds: [holding(obj)]", "    adds: [holding(obj)]\n    aliases: [pick]", 11, "alias 'pick' is already"),
    ],
)
def test_broken_schema_files_say_where_and_what(tmp_path: Path, old: str, new: str, line: int, fragment: str) -> None:
    path = _write(tmp_path, MINIMAL.replace(old, new))
    with pytest.raises(ActionSchemaError) as info:
        load_action_schema(path)
    assert fragment in str(info.value)
    assert info.value.location is not None and info.value.location.line == line, str(info.value)


def test_an_example_the_validator_rejects_is_a_load_error(tmp_path: Path) -> None:
    body = Path(load_action_schema("tabletop").source).read_text(encoding="utf-8")  # type: ignore[arg-type]
    broken = body.replace(
        "new_plan: \"[locate('red block'), pick('red block'),",
        "new_plan: \"[pick('red block'),",
    )
    assert broken != body
    with pytest.raises(ActionSchemaError) as info:
        load_action_schema(_write(tmp_path, broken))
    assert "the validator rejects this plan" in str(info.value)
    assert "examples" not in str(info.value.location)  # a real file position, not a data path
    assert info.value.location.line is not None and info.value.location.line > 90  # type: ignore[union-attr]


def test_unknown_schema_name_suggests_the_closest() -> None:
    with pytest.raises(ActionSchemaError) as info:
        load_action_schema("tabeltop")
    assert "Did you mean 'tabletop'?" in str(info.value)


def test_missing_file_is_reported() -> None:
    with pytest.raises(ActionSchemaError, match="file not found"):
        load_action_schema("no/such/schema.yaml")


def test_programmatic_construction_runs_the_same_checks() -> None:
    with pytest.raises(ValueError, match="unknown action 'finish'"):
        ActionSchema.model_validate(
            {"name": "x", "actions": {"done": {"description": "d"}}, "ends_with": "finish"}
        )


def test_an_answer_example_the_validator_rejects_is_a_load_error(tmp_path: Path) -> None:
    body = Path(load_action_schema("tabletop").source).read_text(encoding="utf-8")  # type: ignore[arg-type]
    broken = body.replace("    holding: orange block\n", "")  # the third answer places without a pick
    assert broken != body
    with pytest.raises(ActionSchemaError) as info:
        load_action_schema(_write(tmp_path, broken))
    assert "the validator rejects this plan" in str(info.value)
    assert info.value.location.line is not None  # type: ignore[union-attr]


def test_format_examples_are_the_answer_examples_else_the_examples_new_plans(tabletop: ActionSchema) -> None:
    answers = prompt_texts(tabletop)["format_examples"].splitlines()
    assert answers == [a.plan for a in tabletop.answer_examples]
    without = tabletop.model_copy(update={"answer_examples": ()})
    assert prompt_texts(without)["format_examples"].splitlines() == [ex.new_plan for ex in tabletop.examples]


def test_plus_descriptions_replace_the_official_ones_only_in_plus_actions(tabletop: ActionSchema) -> None:
    texts = prompt_texts(tabletop)
    for name, spec in tabletop.actions.items():
        assert spec.description.split()[0] in texts["available_actions"]
        if spec.plus_description:
            assert " ".join(spec.plus_description.split()) in texts["plus_actions"]
            assert " ".join(spec.plus_description.split()) not in texts["available_actions"]
    assert render_available_actions(tabletop, plus=True) == texts["plus_actions"]


def test_the_explain_hint_adds_to_the_drop_hint(tabletop: ActionSchema) -> None:
    texts = prompt_texts(tabletop)
    assert texts["explain_failure_hints"].startswith(texts["failure_hints"] + "\n")
    assert tabletop.explain_hints[0] in texts["explain_failure_hints"]
