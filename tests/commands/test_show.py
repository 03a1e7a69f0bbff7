"""``lera-flow show``: stages in order with spec, model, wiring, output and decoding."""

from __future__ import annotations

import json

import pytest

from lera_flow.cli import main


def test_show_lists_stages_in_order_with_their_wiring(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", "lera", "--model", "openai/gpt-4o"]) == 0
    out = capsys.readouterr().out
    assert out.index("1. look") < out.index("2. explain") < out.index("3. replan")
    assert "model:    openai/gpt-4o" in out
    assert "<- input.image (image)" in out
    assert "<- look.output (text)" in out
    assert "temperature=provider-default max_tokens=1000" in out  # as the official calls
    assert "output: replan.output (plan)" in out
    assert "sees images:   yes" in out


def test_show_applies_overrides(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", "ra", "--set", "stages.replan.model=ollama/llava"]) == 0
    assert "model:    ollama/llava" in capsys.readouterr().out


def test_show_of_an_unknown_pipeline_exits_2_with_a_suggestion(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", "lerra"]) == 2
    err = capsys.readouterr().err
    assert "no pipeline named 'lerra'" in err and "Did you mean 'lera'?" in err


def test_show_json_gives_stages_in_order_with_models_and_wiring(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    assert main(["show", "lera", "--model", "openai/gpt-4o", "--json"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["name"] == "lera" and shown["output"] == "replan.output"
    assert [s["id"] for s in shown["stages"]] == ["look", "explain", "replan"]
    assert {s["model"] for s in shown["stages"]} == {"openai/gpt-4o"}
    assert shown["stages"][0]["inputs"]["image"] == "input.image"


def test_show_names_samples_votes_and_stages_that_run_side_by_side(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", "ra-vote", "--set", "stages.replan.vote=first_valid", "--set", "stages.replan.samples=3"]) == 0
    out = capsys.readouterr().out
    assert "samples:  3 (each its own call), vote: first_valid" in out
    assert "side by side" not in out
    assert main(["show", "lera-two-looks"]) == 0
    out = capsys.readouterr().out
    assert "side by side: look, look_plus (neither reads the other)" in out and "samples:" not in out
    assert main(["show", "lera-vote", "--json"]) == 0
    replan = [s for s in json.loads(capsys.readouterr().out)["stages"] if s["id"] == "replan"][0]
    assert (replan["samples"], replan["vote"]) == (5, "majority_valid")
