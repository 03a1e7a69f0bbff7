"""``lera-flow replan``: offline with reference, live against the fake server, JSON output."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from lera_flow.cli import main
from lera_flow.pipeline.examples import example_image
from tests.fakeserver import FakeOpenAIServer
from tests.pipeline.test_runner import vlm_reply

ROOT = Path(__file__).resolve().parents[2]
PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
NEW_PLAN = "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"


@pytest.fixture
def image_file(tmp_path: Path) -> Path:
    path = tmp_path / "frame.png"
    path.write_bytes(example_image().png)
    return path


def test_reference_without_hints_is_refused_like_the_api(image_file: Path, tmp_path: Path) -> None:
    import lera_flow
    from lera_flow.errors import UsageError

    out = subprocess.run(
        [sys.executable, "-m", "lera_flow", "replan", "--pipeline", "lera", "--model", "reference",
         "--instruction", "put the cyan block in the red bowl", "--image", str(image_file),
         "--plan", PLAN, "--failed", "4", "--cache-mode", "off"],
        capture_output=True, text=True, cwd=tmp_path, env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)},
    )
    assert out.returncode == 2, out.stderr
    assert out.stdout == "" and "Traceback" not in out.stderr
    assert "--model reference" in out.stderr and "--hints FILE" in out.stderr
    with pytest.raises(UsageError, match="privileged state"):  # what the Python API says to the same request
        lera_flow.replan(instruction="put the cyan block in the red bowl", image=image_file, plan=PLAN,
                         failed_action="place('red bowl')", model="reference", cache_mode="off")


def test_reference_with_a_hints_file_and_json(
    image_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    hints = tmp_path / "hints.yaml"
    hints.write_text(f"plan: \"{PLAN}\"\nfacts: [the cyan block lies on the table]\nfailure: it was dropped\n")
    code = main(["replan", "--model", "reference", "--instruction", "put the cyan block in the red bowl",
                 "--image", str(image_file), "--plan", PLAN, "--failed", "4", "--hints", str(hints),
                 "--json", "--cache-mode", "off"])
    out = capsys.readouterr().out
    assert code == 0
    payload = json.loads(out)
    assert payload["plan_text"] == NEW_PLAN and payload["model"] == "reference (privileged, not a VLM)"
    assert [s["stage"] for s in payload["stages"]] == ["look", "explain", "replan"]
    assert "it was dropped" in payload["stages"][0]["raw_output"]


def test_live_against_the_fake_server_then_replay(
    fake_openai: FakeOpenAIServer, image_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
) -> None:
    fake_openai.set_default(vlm_reply)
    args = ["replan", "--model", "openai/x", "--api-base", fake_openai.url, "--instruction",
            "put the cyan block in the red bowl", "--image", str(image_file), "--plan", PLAN,
            "--failed", "4", "--cache-dir", str(tmp_path / "c"), "--retries", "0"]
    assert main(args + ["--cache-mode", "record"]) == 0
    assert capsys.readouterr().out.strip() == NEW_PLAN
    calls = len(fake_openai.chat_requests)
    assert calls == 3
    assert main(args + ["--cache-mode", "replay"]) == 0
    assert capsys.readouterr().out.strip() == NEW_PLAN
    assert len(fake_openai.chat_requests) == calls  # replay made no call


def test_failures_exit_1_and_bad_arguments_exit_2(
    fake_openai: FakeOpenAIServer, capsys: pytest.CaptureFixture[str]
) -> None:
    fake_openai.set_default("no idea")
    base = ["replan", "--pipeline", "ra", "--model", "openai/x", "--api-base", fake_openai.url,
            "--instruction", "x", "--plan", PLAN, "--cache-mode", "off", "--retries", "0"]
    assert main(base) == 1
    assert "invalid_plan" in capsys.readouterr().err
    assert main(base[:-4] + ["--failed", "9", "--cache-mode", "off"]) == 2
    assert main(["replan", "--model", "reference", "--instruction", "x", "--plan", PLAN,
                 "--hints", "/nonexistent.yaml"]) == 2
