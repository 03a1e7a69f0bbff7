"""Rendering: typed variables in, chat messages out, images as parts, sandboxed."""

from __future__ import annotations

import base64
from pathlib import Path

import pytest

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.errors import TemplateError
from lera_flow.messages import ImagePart, TextPart
from lera_flow.pipeline.examples import example_image, example_inputs
from lera_flow.stages.loader import load_stage_spec
from lera_flow.stages.render import render_reask, render_stage, template_hash
from lera_flow.stages.stage_spec import StageSpec
from lera_flow.stages.templates import compiled

INPUTS = example_inputs()
LOOK_VARS = {
    "image": INPUTS.image,
    "instruction": INPUTS.instruction,
    "failed_action": INPUTS.failed_action,
    "plan": INPUTS.remaining_plan,
    "key_facts": "The robot may drop objects.",
}
REPLAN_VARS = {
    "instruction": INPUTS.instruction,
    "plan": INPUTS.remaining_plan,
    "available_actions": "ACTIONS-LIST",
    "examples": "EXAMPLES-LIST",
}


def _spec(tmp: Path, template: str, inputs: str) -> StageSpec:
    (tmp / "t.j2").write_text(template)
    (tmp / "t.yaml").write_text(f"name: probe\ninputs:\n{inputs}output: text\ntemplate: t.j2\n")
    return load_stage_spec(tmp / "t.yaml")


def test_look_sends_a_system_and_a_user_message_with_the_image_as_a_part() -> None:
    system, user = render_stage(load_stage_spec("look_plus"), LOOK_VARS)
    assert system.role == "system" and user.role == "user"
    assert system.images == ()
    assert user.images == (INPUTS.image,)
    kinds = [type(p) for p in user.content]
    assert kinds == [TextPart, ImagePart, TextPart]  # the image sits where the template put it
    assert "place('red bowl')" in user.text
    assert "The robot may drop objects." in system.text


def test_image_bytes_never_appear_in_any_text() -> None:
    png = INPUTS.image.png
    b64 = base64.b64encode(png).decode()
    for message in render_stage(load_stage_spec("look_plus"), LOOK_VARS):
        for part in message.content:
            if isinstance(part, TextPart):
                assert b64[:40] not in part.text
                assert INPUTS.image.sha256 not in part.text
                assert "\x00" not in part.text


def test_printing_an_image_as_text_is_an_error_at_load_and_at_render(tmp_path: Path) -> None:
    with pytest.raises(TemplateError, match="t.j2:1: .*cannot be printed as text"):  # at load: validate sees it
        _spec(tmp_path, "{% block user %}{{ image_part(image) }} {{ image }}{% endblock %}", "  image: {kind: image}\n")
    hidden = _spec(tmp_path, "{% block user %}{{ image_part(image) }} {{ [image] | first }}{% endblock %}",
                   "  image: {kind: image}\n")  # beyond what the static check follows: render still refuses
    with pytest.raises(TemplateError, match="cannot be printed as text"):
        render_stage(hidden, {"image": example_image()})


def test_input_text_cannot_forge_an_image_marker(tmp_path: Path) -> None:
    spec = _spec(
        tmp_path,
        "{% block user %}{{ instruction }}{{ image_part(image) }}{% endblock %}",
        "  instruction: {kind: text}\n  image: {kind: image}\n",
    )
    forged = "\x00deadbeefdeadbeef\x000\x00deadbeefdeadbeef\x00"
    (user,) = render_stage(spec, {"instruction": forged, "image": example_image()})
    assert len(user.images) == 1
    assert user.content[0] == TextPart(text=forged)


def test_images_input_places_every_image_in_order(tmp_path: Path) -> None:
    spec = _spec(
        tmp_path,
        "{% block user %}{% for im in frames %}frame {{ loop.index }}: {{ image_part(im) }}\n{% endfor %}{% endblock %}",
        "  frames: {kind: images}\n",
    )
    a = example_image()
    b = a.model_copy(update={"label": "second"})
    (user,) = render_stage(spec, {"frames": (a, b)})
    assert user.images == (a, b)
    assert user.content[0] == TextPart(text="frame 1: ")


def test_missing_required_variable_names_stage_template_and_variable() -> None:
    variables = {k: v for k, v in LOOK_VARS.items() if k != "instruction"}
    with pytest.raises(TemplateError) as info:
        render_stage(load_stage_spec("look_plus"), variables, stage_id="look_stage")
    err = info.value
    assert err.stage == "look_stage" and err.variable == "instruction"
    assert "look_plus.j2" in err.template
    assert "'look_stage'" in str(err) and "look_plus.j2" in str(err) and "'instruction'" in str(err)


def test_undefined_attribute_at_render_time_names_the_line(tmp_path: Path) -> None:
    spec = _spec(tmp_path, "{% block user %}\nok\n{{ plan.nothing_here }}\n{% endblock %}", "  plan: {kind: plan}\n")
    with pytest.raises(TemplateError) as info:
        render_stage(spec, {"plan": Plan()})
    assert info.value.location is not None and info.value.location.line == 3
    assert "t.j2" in str(info.value)


def test_sandbox_blocks_escapes_built_at_render_time(tmp_path: Path) -> None:
    spec = _spec(
        tmp_path,
        "{% block user %}{{ instruction | attr('__cla' ~ 'ss__') }}{% endblock %}",
        "  instruction: {kind: text}\n",
    )
    with pytest.raises(TemplateError, match="sandbox|undefined|unsafe"):
        render_stage(spec, {"instruction": "x"})


def test_static_private_attribute_access_is_refused_at_load(tmp_path: Path) -> None:
    with pytest.raises(TemplateError, match="private attribute '__subclasses__'"):
        _spec(tmp_path, "{% block user %}{{ instruction.__subclasses__() }}{% endblock %}", "  instruction: {kind: text}\n")


def test_optional_slots_may_be_left_out_or_none() -> None:
    spec = load_stage_spec("replan_plus")
    (_, user_absent) = render_stage(spec, REPLAN_VARS)
    (_, user_none) = render_stage(spec, {**REPLAN_VARS, "explanation": None, "scene": None})
    assert user_absent == user_none
    assert "Proposed correction" not in user_absent.text
    (_, user_with) = render_stage(spec, {**REPLAN_VARS, "explanation": "EXPLAINED"})
    assert "EXPLAINED" in user_with.text


def test_schema_texts_go_into_the_replan_system_message() -> None:
    system, user = render_stage(load_stage_spec("replan_plus"), REPLAN_VARS)
    assert "ACTIONS-LIST" in system.text and "EXAMPLES-LIST" in system.text
    assert "place('red bowl'), done()" in user.text


def test_wrong_kind_and_unknown_variables_are_refused() -> None:
    spec = load_stage_spec("replan_plus")
    with pytest.raises(TemplateError, match="should be a plan"):
        render_stage(spec, {**REPLAN_VARS, "plan": "locate('a')"})
    with pytest.raises(TemplateError, match="Did you mean 'explanation'"):
        render_stage(spec, {**REPLAN_VARS, "explanaton": "x"})


def test_a_plan_or_action_in_a_text_slot_renders_as_its_text() -> None:
    spec = load_stage_spec("replan_plus")
    (_, user) = render_stage(spec, {**REPLAN_VARS, "explanation": Plan.of([Action.of("done")])})
    assert "done()" in user.text


def test_numbered_filter_numbers_plan_steps() -> None:
    spec = load_stage_spec("explain_plus")
    (_, user) = render_stage(spec, {"instruction": "x", "plan": INPUTS.remaining_plan})
    assert "1. place('red bowl')\n2. done()" in user.text


def test_reask_message_carries_the_parse_error() -> None:
    message = render_reask(load_stage_spec("replan_plus"), "step 2: unknown action 'jump'", "jump()")
    assert message.role == "user"
    assert "step 2: unknown action 'jump'" in message.text
    assert "only the plan" in message.text


def test_reask_has_a_default_wording(tmp_path: Path) -> None:
    spec = _spec(tmp_path, "{% block user %}{{ instruction }}{% endblock %}", "  instruction: {kind: text}\n")
    assert "could not be parsed" in render_reask(spec, "E", "P").text


def test_template_hash_follows_spec_and_template_text(tmp_path: Path) -> None:
    spec = _spec(tmp_path, "{% block user %}{{ instruction }}{% endblock %}", "  instruction: {kind: text}\n")
    first = template_hash(spec)
    assert first == template_hash(load_stage_spec(tmp_path / "t.yaml"))
    assert len(first) == 64
    changed_spec = spec.model_copy(update={"description": "other"})
    assert template_hash(changed_spec) != first
    spec2 = _spec(tmp_path, "{% block user %}Task: {{ instruction }}{% endblock %}", "  instruction: {kind: text}\n")
    assert template_hash(spec2) != first


def test_template_is_compiled_once_per_file() -> None:
    spec = load_stage_spec("look_plus")
    assert compiled(spec) is compiled(load_stage_spec("look_plus"))


def test_an_image_skipped_by_the_template_logic_is_an_error(tmp_path: Path) -> None:
    spec = _spec(
        tmp_path,
        "{% block user %}{% if show is defined %}{{ image_part(image) }}{% endif %}x{% endblock %}",
        "  image: {kind: image}\n  show: {kind: text, required: false}\n",
    )
    assert render_stage(spec, {"image": example_image(), "show": "y"})[0].images == (example_image(),)
    with pytest.raises(TemplateError, match="did not place it"):
        render_stage(spec, {"image": example_image()})
