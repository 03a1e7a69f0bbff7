"""``lera-flow render --example``: the exact messages, with images summarised."""

from __future__ import annotations

import base64

import pytest

from lera_flow.cli import main
from lera_flow.commands.render import png_size
from lera_flow.pipeline.examples import example_image


def test_render_look_shows_both_messages_and_summarises_the_image(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "lera-plus", "--stage", "look", "--example"]) == 0
    out = capsys.readouterr().out
    assert "--- system ---" in out and "--- user ---" in out
    image = example_image()
    assert f"[image: 240x240 PNG, sha256 {image.sha256[:12]}…" in out
    assert base64.b64encode(image.png).decode()[:40] not in out
    assert "Action that failed: place('red bowl')" in out


def test_render_the_official_look_as_one_user_message(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "lera", "--stage", "look", "--example"]) == 0
    out = capsys.readouterr().out
    assert "1 message(s)" in out and "--- system ---" not in out
    assert "[place('red bowl'), done()]" in out  # the whole current plan
    assert f"[image: 240x240 PNG, sha256 {example_image().sha256[:12]}…" in out


def test_render_text_stage_has_no_image(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "era", "--stage", "explain", "--example"]) == 0
    assert "[image:" not in capsys.readouterr().out


def test_render_unknown_stage_suggests_one(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "lera", "--stage", "explian", "--example"]) == 2
    err = capsys.readouterr().err
    assert "has no stage 'explian'" in err and "(stages: look, explain, replan); did you mean 'explain'?" in err


def test_render_without_example_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "lera", "--stage", "look"]) == 2
    assert "--example" in capsys.readouterr().err


def test_png_size_reads_the_header() -> None:
    assert png_size(example_image().png) == (240, 240)
    assert png_size(b"GIF89a") is None


def test_render_example_for_virtualhome_uses_its_schema_and_schematic(capsys) -> None:  # type: ignore[no-untyped-def]
    from lera_flow.cli import main as cli_main

    assert cli_main(["render", "lera", "--stage", "look", "--example", "--env", "virtualhome"]) == 0
    out = capsys.readouterr().out
    assert "schematic, not a camera image" in out
    assert "microwave (297)" in out or "dishwasher (431)" in out or "freezer (289)" in out
    assert "robot may drop" not in out  # no tabletop facts leak into a household prompt


def test_render_applies_overrides_and_says_how_often_a_voting_stage_is_sent(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "ra-vote", "--stage", "replan", "--example", "--set", "stages.replan.samples=3"]) == 0
    out = capsys.readouterr().out
    assert "# sent 3 times (samples: 3, each its own call); vote: majority" in out
    assert main(["render", "ra", "--stage", "replan", "--example"]) == 0
    assert "# sent" not in capsys.readouterr().out
    assert main(["render", "ra-vote", "--stage", "replan", "--example", "--set", "stages.replan.vote=best"]) == 2
    assert "--set stages.replan.vote=best" in capsys.readouterr().err
