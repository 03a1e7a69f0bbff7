"""YAML with positions: locations of keys and values, and the files it refuses."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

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


LIMITED = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))  # 1 GiB: the bomb needs far more
from lera_flow.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _run_limited(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", LIMITED, *args], capture_output=True, text=True,
                          timeout=120, cwd=str(Path(__file__).resolve().parent.parent))


def test_an_alias_bomb_is_refused_in_bounded_memory_and_time() -> None:
    done = _run_limited("validate", "tests/bad_inputs/config/pipelines/billion_laughs.yaml")
    assert done.returncode == 2, done.stderr
    assert "alias '*a' is not supported" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("".join(" " * i + f"k{i}:\n" for i in range(3000)) + " " * 3000 + "v\n", "the limit is 2.1 MB"),
        ("".join(" " * i + f"k{i}:\n" for i in range(1200)) + " " * 1200 + "v\n", "deeper than 50"),
        ("a: " + "[" * 1000 + "]" * 1000 + "\n", "nesting depth"),
        ("- " * 5000 + "x\n", "deeper than 50"),
    ],
    ids=["block-3000-deep", "block-1200-deep", "flow-1000-deep", "list-5000-deep"],
)
def test_deep_or_huge_files_are_located_errors_not_recursion(tmp_path: Path, text: str, problem: str) -> None:
    path = tmp_path / "deep.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=problem):
        load_yaml_source(path)


def test_a_deep_hints_file_is_a_one_line_error(tmp_path: Path) -> None:
    hints = tmp_path / "hints.yaml"
    hints.write_text("plan: " + "[" * 5000 + "]" * 5000 + "\n")
    done = _run_limited("replan", "--instruction", "x", "--plan", "done()", "--hints", str(hints),
                        "--cache-mode", "off")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert str(hints.name) in done.stderr and "nesting" in done.stderr


def test_an_alias_in_a_set_override_is_refused() -> None:
    from lera_flow.errors import PipelineError
    from lera_flow.pipeline.loader import load_pipeline

    with pytest.raises(PipelineError, match="alias"):
        load_pipeline("lera", overrides=["stages.look.inputs=&x [*x]"])


@pytest.mark.parametrize("kind", ["directory", "fifo"])
def test_a_path_that_is_not_a_file_says_what_it_is(tmp_path: Path, kind: str) -> None:
    path = tmp_path / "thing.yaml"
    if kind == "directory":
        path.mkdir()
    else:
        os.mkfifo(path)
    with pytest.raises(ConfigError, match=f"is a {kind if kind == 'directory' else 'FIFO'}"):
        load_yaml_source(path)


def test_a_file_that_is_not_utf8_is_a_located_error(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(ConfigError, match="not UTF-8"):
        load_yaml_source(path)


def test_data_files_may_use_aliases_but_their_expansion_is_bounded() -> None:
    from dataclasses import replace

    from lera_flow.yaml_source import DATA_LIMITS

    reused = parse_yaml_source("a: &g {nodes: [1, 2]}\nb: *g\n", "tasks.yaml", limits=DATA_LIMITS)
    assert reused.data == {"a": {"nodes": [1, 2]}, "b": {"nodes": [1, 2]}}
    bomb = (Path(__file__).resolve().parent / "bad_inputs/config/pipelines/billion_laughs.yaml").read_text()
    with pytest.raises(ConfigError, match="expands to more than 10,000 values"):
        parse_yaml_source(bomb, "bomb.yaml", limits=replace(DATA_LIMITS, max_values=10_000))
    with pytest.raises(ConfigError, match="contains it"):
        parse_yaml_source("a: &x [*x]\n", "self.yaml", limits=DATA_LIMITS)


def test_an_indentation_error_names_both_indents_and_the_line_above() -> None:
    text = "name: x\nstages:\n  look:\n    uses: look\n   inputs:\n      image: input.image\noutput: look.output\n"
    with pytest.raises(PipelineError) as info:
        parse_yaml_source(text, "p.yaml", error=PipelineError)
    message = str(info.value)
    assert message.startswith("p.yaml:5:4: YAML syntax error")
    assert "check the indentation: line 5 is indented by 3 spaces, line 4 above ('uses: look') by 4" in message


def test_data_limits_count_values_while_parsing_keys_aside() -> None:
    from lera_flow.yaml_source import YamlLimits

    limits = YamlLimits(max_values=10, aliases=True)
    fits = "a: 1\nb: [2, 3]\nc: {d: 4, e: [5, 6]}\n"  # 10 values (the root and each list count), keys apart
    assert parse_yaml_source(fits, "fits.yaml", limits=limits).data["c"] == {"d": 4, "e": [5, 6]}
    with pytest.raises(ConfigError) as info:
        parse_yaml_source(fits + "h: 7\n", "over.yaml", limits=limits)
    assert str(info.value).startswith("over.yaml:4:4: the file holds more than 10 values")


def test_an_alias_bomb_in_a_data_file_is_refused_before_it_is_expanded() -> None:
    import time

    from lera_flow.yaml_source import DATA_LIMITS

    bomb = (Path(__file__).resolve().parent / "bad_inputs/config/pipelines/billion_laughs.yaml").read_text()
    started = time.perf_counter()
    with pytest.raises(ConfigError, match="expands to more than 5,000,000 values"):
        parse_yaml_source(bomb, "bomb.yaml", limits=DATA_LIMITS)
    assert time.perf_counter() - started < 1.0  # it was 34-58 s when the expansion was built to the limit
