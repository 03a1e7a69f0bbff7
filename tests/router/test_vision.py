"""The vision check: a stage sending images to a model not known to see them is named
before any call; ``--vision`` and the pipeline file's ``vision:`` override litellm's list."""

from __future__ import annotations

import json
from pathlib import Path

from lera_flow.cli import main
from lera_flow.router.vision import check_vision, sees_images
from tests.provider_fakes import ProviderFake
from tests.router.builders import PNG

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"


def test_litellm_list_then_overrides() -> None:
    assert sees_images("openai/gpt-4o", {}) is True
    assert sees_images("openai/gpt-3.5-turbo", {}) is False
    assert sees_images("openai/gpt-3.5-turbo", {"openai/gpt-3.5-turbo": True}) is True
    assert sees_images("ollama/llava", {}) is None  # litellm would ask the Ollama server: unknown
    answers, warnings = check_vision([("look", "openai/gpt-4o"), ("look", "ollama/llama3")], {})
    assert answers == {"openai/gpt-4o": True, "ollama/llama3": None}
    assert warnings == ["stage 'look' sends images to ollama/llama3, which is not known to see images; it would "
                        "answer blind. If it does see them: --vision ollama/llama3=true (or vision: in the "
                        "pipeline file)"]


def replan_argv(tmp_path: Path, url: str, *extra: str) -> list[str]:
    frame = tmp_path / "frame.png"
    frame.write_bytes(PNG)
    return ["replan", "--instruction", "put the cyan block in the red bowl", "--image", str(frame), "--plan", PLAN,
            "--failed", "4", "--api-base", url, "--cache-mode", "off", "--objects", "cyan block,red bowl", *extra]


def test_a_text_only_model_is_named_before_the_first_call(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    with ProviderFake("openai", PLAN) as fake:
        assert main(replan_argv(tmp_path, fake.url, "--model", "openai/gpt-3.5-turbo")) == 0
        err = capsys.readouterr().err
        assert len(fake.requests) == 3
        warnings = [line for line in err.splitlines() if "warning" in line]
        assert warnings == ["lera-flow replan: warning: stage 'look' sends images to openai/gpt-3.5-turbo, which is "
                            "not a vision model in litellm's list; it would answer blind. If it does see them: "
                            "--vision openai/gpt-3.5-turbo=true (or vision: in the pipeline file)"]
        assert main(replan_argv(tmp_path, fake.url, "--model", "openai/gpt-3.5-turbo",
                                "--vision", "openai/gpt-3.5-turbo=true")) == 0
        assert "warning" not in capsys.readouterr().err


def test_the_pipeline_files_vision_and_run_json(tmp_path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from tests.commands.test_provider_runs import planner, run_args

    pipelines = Path(__file__).resolve().parents[2] / "pipelines" / "lera.yaml"
    own = tmp_path / "lera-llava.yaml"
    own.write_text(pipelines.read_text().replace("name: lera", "name: lera-llava", 1)
                   + "vision:\n  ollama/llava: true\n")
    with ProviderFake("ollama", planner) as fake:
        args = run_args(tmp_path / "r", fake, "ollama")
        args[args.index("--pipeline") + 1] = str(own)
        assert main(args) == 0
    assert "warning" not in capsys.readouterr().err
    run = json.loads((tmp_path / "r" / "run.json").read_text())
    (resolved,) = run["resolved_pipelines"].values()
    assert resolved["vision"] == {"ollama/llava": True}
