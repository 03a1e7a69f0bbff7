"""Shipped stage specs load, and loading checks the spec and its template."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from lera_flow import resources
from lera_flow.errors import StageSpecError, TemplateError
from lera_flow.stages.loader import load_stage_spec

OFFICIAL = ["look", "explain", "replan", "replan_with_image"]
PLUS = [f"{name}_plus" for name in OFFICIAL]
SHIPPED = OFFICIAL + PLUS


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_stage_spec_loads(name: str) -> None:
    spec = load_stage_spec(name)
    assert spec.name == name
    assert spec.source is not None and spec.source.name == f"{name}.yaml"
    if name in OFFICIAL:  # as the official calls: max_tokens 1000, the provider's temperature
        assert spec.decoding.temperature is None and spec.decoding.max_tokens == 1000
    else:
        assert spec.decoding.temperature == 0.0


def test_shipped_specs_are_all_listed() -> None:
    assert set(SHIPPED) <= set(resources.available("stages"))


def test_only_look_and_the_baseline_see_images() -> None:
    with_images = {
        name for name in SHIPPED
        if any(i.kind in ("image", "images") for i in load_stage_spec(name).inputs.values())
    }
    assert with_images == {"look", "replan_with_image", "look_plus", "replan_with_image_plus"}


def test_plan_stages_allow_reasks_and_have_a_reask_message() -> None:
    for name in ("replan", "replan_with_image", "replan_plus", "replan_with_image_plus"):
        spec = load_stage_spec(name)
        assert spec.output == "plan"
        assert spec.reasks == 2
        assert spec.reask_template and "{{ error }}" in spec.reask_template


def test_templates_do_not_hard_code_the_tabletop_vocabulary() -> None:
    for name in SHIPPED:
        spec = load_stage_spec(name)
        source = (spec.source.parent / spec.template).read_text()
        text = re.sub(r"\{%.*?%\}", "", source).lower()  # prose only, not Jinja tags
        for word in ("block", "bowl", "pick(", "place(", "locate("):
            assert word not in text, (name, word)


def test_unknown_name_suggests_a_close_one() -> None:
    with pytest.raises(StageSpecError) as info:
        load_stage_spec("explian")
    assert info.value.suggestion == "explain"


def _write_spec(tmp: Path, template: str, inputs: str = "  instruction: {kind: text}\n") -> Path:
    (tmp / "t.j2").write_text(template)
    path = tmp / "t.yaml"
    path.write_text(f"name: t\ninputs:\n{inputs}output: text\ntemplate: t.j2\n")
    return path


def test_a_template_changed_on_disk_is_recompiled_on_the_next_load(tmp_path: Path) -> None:
    path = _write_spec(tmp_path, "{% block user %}A {{ instruction }}{% endblock %}")
    load_stage_spec(path)
    _write_spec(tmp_path, "{% block user %}B {{ instruction }} and {{ goal }}{% endblock %}")
    with pytest.raises(TemplateError, match="'goal'"):
        load_stage_spec(path)


def test_text_outside_the_blocks_is_refused(tmp_path: Path) -> None:
    path = _write_spec(tmp_path, "Hello {{ instruction }}\n{% block user %}x{% endblock %}")
    with pytest.raises(TemplateError, match="outside"):
        load_stage_spec(path)


def test_a_template_without_a_user_block_is_refused(tmp_path: Path) -> None:
    path = _write_spec(tmp_path, "{% block system %}x{% endblock %}")
    with pytest.raises(TemplateError, match="no \\{% block user %\\}"):
        load_stage_spec(path)


def test_reasks_on_a_text_stage_is_refused(tmp_path: Path) -> None:
    path = _write_spec(tmp_path, "{% block user %}{{ instruction }}{% endblock %}")
    path.write_text(path.read_text() + "reasks: 1\n")
    with pytest.raises(StageSpecError, match="only applies to stages whose output is a plan"):
        load_stage_spec(path)
