"""Providers by entry point: a third-party provider is named by its model string
from the CLI (and so from pipeline files and the service, which share the router)."""

from __future__ import annotations

import json

import pytest

from lera_flow.cli import main
from lera_flow.router import Router, RouterSettings, registry
from tests.router.builders import request
from tests.router.echo_provider import EchoProvider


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
