"""Validation errors from pydantic become located errors with did-you-mean."""

from __future__ import annotations

import pytest

from lera_flow.errors import PipelineError, StageSpecError
from lera_flow.located_validation import dotted, fields_at, parse_model, type_at
from lera_flow.pipeline.pipeline_spec import PipelineSpec, StageNode
from lera_flow.stages.stage_spec import StageSpec
from lera_flow.yaml_source import parse_yaml_source


def _parse(text: str, model=PipelineSpec, error=PipelineError):
    return parse_model(parse_yaml_source(text, "x.yaml", error=error), model, error=error)


def test_unknown_key_points_at_the_key_and_suggests_the_field() -> None:
    with pytest.raises(PipelineError) as info:
        _parse("name: a\nstages:\n  r: {uses: replan, modle: x}\noutput: r.output\n")
    err = info.value
    assert str(err.location) == "x.yaml:3:21"
    assert err.suggestion == "model"
    assert "unknown key 'modle' in stages.r" in str(err)
    assert "Did you mean 'model'?" in str(err)


def test_misspelled_required_key_reports_the_typo_not_the_missing_key() -> None:
    with pytest.raises(PipelineError) as info:
        _parse("name: a\nstags: {}\noutput: r.output\n")
    assert info.value.suggestion == "stages"
    assert "more problem" not in str(info.value)


def test_wrong_type_points_at_the_value_and_shows_it() -> None:
    with pytest.raises(PipelineError) as info:
        _parse("name: a\nstages:\n  r:\n    uses: [replan]\noutput: r.output\n")
    assert str(info.value.location) == "x.yaml:4:11"
    assert info.value.got == "['replan']"


def test_literal_choice_gets_a_suggestion() -> None:
    text = "name: s\ninputs: {}\noutput: txet\ntemplate: t.j2\n"
    with pytest.raises(StageSpecError) as info:
        _parse(text, StageSpec, StageSpecError)
    assert info.value.suggestion == "text"


def test_first_problem_in_file_order_is_reported_with_a_count() -> None:
    text = "name: a\nstages:\n  r: {uses: 1}\n  s: {uses: 2}\noutput: r.output\n"
    with pytest.raises(PipelineError) as info:
        _parse(text)
    assert info.value.location.line == 3
    assert "1 more problem" in str(info.value)


def test_loader_only_fields_cannot_be_set_from_yaml() -> None:
    with pytest.raises(StageSpecError, match="unknown key 'source'"):
        _parse("name: s\ninputs: {}\noutput: text\ntemplate: t.j2\nsource: /etc\n", StageSpec, StageSpecError)


def test_type_walk_and_helpers() -> None:
    assert type_at(PipelineSpec, ("stages", "look")) is StageNode
    assert "uses" in (fields_at(PipelineSpec, ("stages", "look")) or [])
    assert fields_at(PipelineSpec, ("stages",)) is None
    assert dotted(("stages", "look", "inputs", 0)) == "stages.look.inputs[0]"
