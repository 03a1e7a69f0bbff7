"""YAML with positions: locations of keys and values, and the files it refuses."""

from __future__ import annotations

import pytest

from lera_flow.errors import ConfigError, PipelineError
from lera_flow.yaml_source import load_yaml_source, parse_yaml_source

TEXT = """\
name: lera
stages:
  look:
    uses: look
    inputs: {image: input.image}
items:
  - first
  - second
"""


def test_keys_and_values_have_one_based_line_and_column() -> None:
    src = parse_yaml_source(TEXT, "p.yaml")
    assert src.data["stages"]["look"]["inputs"] == {"image": "input.image"}
    assert str(src.location(("stages", "look", "uses"), at="key")) == "p.yaml:4:5"
    assert str(src.location(("stages", "look", "uses"))) == "p.yaml:4:11"
    assert str(src.location(("stages", "look", "inputs", "image"))) == "p.yaml:5:21"
    assert str(src.location(("items", 1))) == "p.yaml:8:5"


def test_location_of_a_missing_entry_falls_back_to_its_parent() -> None:
    src = parse_yaml_source(TEXT, "p.yaml")
    assert str(src.location(("stages", "look", "model"))) == str(src.location(("stages", "look")))


def test_duplicate_key_is_refused_at_the_second_occurrence() -> None:
    with pytest.raises(ConfigError) as info:
        parse_yaml_source("a: 1\nb: 2\na: 3\n", "d.yaml")
    assert str(info.value.location) == "d.yaml:3:1"
    assert "duplicate key 'a' (first defined at line 1)" in str(info.value)


def test_tab_indentation_is_refused_with_its_position() -> None:
    with pytest.raises(ConfigError) as info:
        parse_yaml_source("a:\n  b: 1\n \tc: 2\n", "t.yaml")
    assert str(info.value.location) == "t.yaml:3:2"
    assert "tab character in indentation" in str(info.value)


def test_syntax_error_names_the_place_and_the_open_bracket() -> None:
    with pytest.raises(ConfigError) as info:
        parse_yaml_source("a: {b: 1\nc: 2\n", "s.yaml")
    assert str(info.value.location) == "s.yaml:2:2"
    assert "starts at line 1, column 4" in str(info.value)


def test_keys_stay_strings_even_when_yaml_would_read_a_bool() -> None:
    src = parse_yaml_source("on: 1\n3: x\nyes: no\n", "k.yaml")
    assert src.data == {"on": 1, "3": "x", "yes": False}


@pytest.mark.parametrize("text", ["? [a, b]\n: c\n", "<<: {a: 1}\n"])
def test_complex_and_merge_keys_are_refused(text: str) -> None:
    with pytest.raises(ConfigError):
        parse_yaml_source(text, "c.yaml")


def test_empty_file_and_missing_file_raise_the_callers_error_class(tmp_path) -> None:
    with pytest.raises(PipelineError, match="file is empty"):
        parse_yaml_source("# only a comment\n", "e.yaml", error=PipelineError)
    with pytest.raises(PipelineError, match="file not found"):
        load_yaml_source(tmp_path / "nope.yaml", error=PipelineError)


def test_scalars_keep_their_yaml_types() -> None:
    src = parse_yaml_source("f: 0.5\ni: 3\ns: '3'\nn: null\nb: true\n", "v.yaml")
    assert src.data == {"f": 0.5, "i": 3, "s": "3", "n": None, "b": True}
