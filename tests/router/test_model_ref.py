"""A model string is read in one place: ``model_ref`` says what it names, everyone else asks it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from lera_flow.router import registry
from lera_flow.router.model_ref import ModelRef, model_ref
from lera_flow.router.reference import REFERENCE_LABEL, is_reference
from lera_flow.router.router import provider_of

PACKAGE = Path(__file__).resolve().parents[2] / "lera_flow"


@pytest.mark.parametrize(("text", "provider", "name"), [
    ("openai/gpt-4o", "openai", "gpt-4o"),
    ("openrouter/meta/llama-3", "openrouter", "meta/llama-3"),
    ("azure/my-deployment", "azure", "my-deployment"),
    ("reference", "reference", ""),
    ("scripted/replies.yaml", "scripted", "replies.yaml"),
    ("gpt-4o", "gpt-4o", ""),
])
def test_provider_and_name(text: str, provider: str, name: str) -> None:
    ref = model_ref(text)
    assert (ref.text, ref.provider, ref.name) == (text, provider, name)
    assert provider_of(text) == provider  # the router's own helper reads the same


def test_what_a_model_string_says() -> None:
    assert model_ref("reference").is_reference and model_ref("reference/v2").is_reference
    assert not model_ref("referenced/x").is_reference and not is_reference("openai/reference")
    assert model_ref("reference").label == REFERENCE_LABEL and model_ref("openai/gpt-4o").label == "openai/gpt-4o"
    assert model_ref("scripted/a.yaml").reads_a_file and not model_ref("scripted").reads_a_file
    assert [model_ref(m).in_process for m in ("reference", "scripted/a.yaml", "openai/gpt-4o", "ollama/llava")] == \
        [True, True, False, False]
    assert model_ref("openai/gpt-4o").served_by_litellm and not model_ref("reference").served_by_litellm


def test_a_registered_provider_is_not_litellms(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(registry.BUILTIN_PROVIDERS, "echo", "tests.router.echo_provider:make")
    registry.provider_targets.cache_clear()
    try:
        ref = model_ref("echo/v1")
        assert ref.registered and not ref.served_by_litellm and not ref.in_process
    finally:
        registry.provider_targets.cache_clear()


def test_a_model_ref_is_a_frozen_value() -> None:
    ref = model_ref("openai/gpt-4o")
    assert ref == ModelRef(text="openai/gpt-4o", provider="openai", name="gpt-4o")
    with pytest.raises(Exception):
        ref.provider = "anthropic"  # type: ignore[misc]


SPLITS = re.compile(r"""model\w*\.(partition|split|rsplit)\(\s*["']/|startswith\(\s*["'](reference|scripted|openai|"""
                    r"""ollama|azure|anthropic|gemini)\b""")


def test_no_module_outside_the_router_splits_a_model_string() -> None:
    found = [f"{path.relative_to(PACKAGE)}:{number}: {line.strip()}"
             for path in sorted(PACKAGE.rglob("*.py")) if "router" not in path.relative_to(PACKAGE).parts
             for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
             if SPLITS.search(line)]
    assert found == []
