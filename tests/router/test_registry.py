"""Providers by entry point: a third-party provider is named by its model string
from the CLI, a pipeline file and the service alike."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lera_flow.cli import main
from lera_flow.router import Router, RouterSettings, registry
from tests.router.builders import request
from tests.router.echo_provider import PLAN, EchoProvider


@pytest.fixture
def echo(monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    monkeypatch.setitem(registry.BUILTIN_PROVIDERS, "echo", "tests.router.echo_provider:make")
    registry.provider_targets.cache_clear()
    yield
    registry.provider_targets.cache_clear()


def test_reference_comes_from_the_registry_too() -> None:
    assert "reference" in registry.provider_targets()
    name, provider = Router(RouterSettings(cache_mode="off")).provider_for("reference")
    assert name == "reference" and getattr(provider, "privileged", False)


def test_a_registered_provider_serves_its_model_strings(echo: None) -> None:
    router = Router(RouterSettings(cache_mode="off", retries=0))
    completion = router.complete(request("echo/any-model"))
    name, provider = router.provider_for("echo/other")
    assert isinstance(provider, EchoProvider) and provider.settings is router.settings
    assert completion.provider == "echo" and completion.model_id == "echo:echo/any-model"


def test_a_registered_provider_from_the_command_line(echo: None, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["replan", "--pipeline", "ra", "--model", "echo/v1", "--instruction", "put the cyan block in the red bowl",
                 "--plan", "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()",
                 "--failed", "4", "--cache-mode", "off", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["model"] == "echo/v1" and result["stages"][0]["model"] == "echo/v1"


def test_an_unknown_provider_is_still_a_usage_error(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["replan", "--pipeline", "ra", "--model", "nosuch/v1", "--instruction", "x",
                 "--plan", "done()", "--failed", "1", "--cache-mode", "off"]) == 2
    assert "knows no provider 'nosuch'" in capsys.readouterr().err


def test_a_registered_provider_from_a_pipeline_file(echo: None, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from lera_flow.pipeline.api import replan_result
    from lera_flow.pipeline.loader import load_pipeline

    shipped = (Path(__file__).resolve().parents[2] / "pipelines" / "ra.yaml").read_text()
    pipeline_file = tmp_path / "echoing.yaml"
    pipeline_file.write_text(shipped.replace("    uses: replan\n", "    uses: replan\n    model: echo/from-file\n"))
    pipeline = load_pipeline(str(pipeline_file), default_model="openai/gpt-4o")
    assert [stage.model for stage in pipeline.stages] == ["echo/from-file"]
    result = replan_result(instruction="put the cyan block in the red bowl", plan=PLAN, pipeline=pipeline,
                           failed_action="place('red bowl')", model="openai/gpt-4o", cache_mode="off")
    assert result.plan is not None and result.stages[0].model == "echo/from-file"


def test_a_registered_provider_from_the_service(echo: None) -> None:
    from lera_flow.router.build import build_router
    from lera_flow.service.catalog import Catalog
    from lera_flow.service.replanning import Failure, Payload, Replanner
    from lera_flow.service.settings import ServiceSettings

    settings = ServiceSettings(trace_path=None, default_model="echo/served", allow_models=("echo/*",))
    catalog = Catalog(search_path=(), overrides=(), default_model=settings.default_model)
    replanner = Replanner(settings, build_router(settings.router), catalog)
    for model in (None, "echo/chosen"):
        body = {"instruction": "put the cyan block in the red bowl", "plan": PLAN, "failed_action": 4,
                "pipeline": "ra", **({"model": model} if model else {})}
        answer = replanner.run(Payload(json=json.dumps(body).encode()), request_id="r", trace={})
        assert not isinstance(answer, Failure), answer
        assert answer.model == (model or "echo/served")
