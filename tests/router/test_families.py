"""``--api-base`` normalisation per provider family, and whose host a key may go to."""

from __future__ import annotations

import pytest

from lera_flow.router.families import FAMILIES, family_of, normalise_api_base
from lera_flow.router.keys import PLACEHOLDER_KEY, api_key_for, own_host
from lera_flow.router.settings import RouterSettings


@pytest.mark.parametrize("family", FAMILIES, ids=lambda f: f.name)
def test_every_form_of_a_family_normalises_to_one_base(family) -> None:  # type: ignore[no-untyped-def]
    provider = family.prefixes[0]
    bases = {normalise_api_base(provider, form.replace("HOST", "http://lab:8000").replace("DEPLOYMENT", "d"))
             for form in family.forms}
    assert len(bases) == 1, bases
    (base,) = bases
    assert family.url_for(base, f"{provider}/m").startswith(base)


@pytest.mark.parametrize(("provider", "given", "expected"), [
    ("openai", "http://lab:8000", "http://lab:8000/v1"),
    ("openai", "http://lab:8000/v1/", "http://lab:8000/v1"),
    ("anthropic", "http://lab:8000/v1", "http://lab:8000"),
    ("gemini", "http://lab:8000", "http://lab:8000/v1beta"),
    ("ollama", "http://lab:11434/v1", "http://lab:11434"),
    ("azure", "https://r.openai.azure.com/openai/deployments/x/chat/completions", "https://r.openai.azure.com"),
    ("some_other", "http://lab/anything", "http://lab/anything"),
])
def test_normalised_bases(provider: str, given: str, expected: str) -> None:
    assert normalise_api_base(provider, given) == expected


def test_keys_stay_with_their_own_host(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("AZURE_API_BASE", raising=False)
    assert own_host("openai", None) and own_host("openai", "https://api.openai.com/v1")
    assert not own_host("openai", "http://lab-server/v1")
    assert own_host("azure", "https://myres.openai.azure.com") and not own_host("azure", "http://lab")
    assert api_key_for("openai", RouterSettings(cache_mode="off")) is None  # litellm reads OPENAI_API_KEY
    assert api_key_for("openai", RouterSettings(cache_mode="off", api_base="http://lab/v1")) == PLACEHOLDER_KEY
    assert api_key_for("ollama", RouterSettings(cache_mode="off", api_base="http://lab")) is None
    monkeypatch.setenv("LAB_KEY", "lab-secret-123")
    settings = RouterSettings(cache_mode="off", api_base="http://lab/v1", api_key_env="LAB_KEY")
    assert api_key_for("anthropic", settings) == "lab-secret-123"
    assert family_of("hosted_vllm") is family_of("lm_studio")


def test_provider_facts_come_from_the_families_table() -> None:
    from lera_flow.router.families import asks_its_server, base_variables, needs_no_key

    assert [p for f in FAMILIES for p in f.prefixes if asks_its_server(p)] == ["ollama", "ollama_chat"]
    assert {p for f in FAMILIES for p in f.prefixes if needs_no_key(p)} == {"hosted_vllm", "lm_studio", "ollama",
                                                                           "ollama_chat"}
    assert base_variables("openai") == ("OPENAI_API_BASE", "OPENAI_BASE_URL")
    assert base_variables("hosted_vllm") == ("HOSTED_VLLM_API_BASE",) and base_variables("lm_studio") == (
        "LM_STUDIO_API_BASE",)
    assert base_variables("ollama") == ("OLLAMA_API_BASE",) and base_variables("mistral") == base_variables("x") == ()
