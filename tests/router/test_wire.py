"""Each provider family on the wire, against a loopback fake of its native API.

The image must arrive byte-identical in the family's own form, max_tokens and
temperature in its own fields, every documented ``--api-base`` spelling must
reach the endpoint, a 429 must be waited out for the delay the family asked
for (Gemini: in the body), a quota error must not be retried, and no
provider's key may reach a server that is not that provider's own.
"""

from __future__ import annotations

import time

import pytest

from lera_flow.errors import AuthenticationError, ProviderError, QuotaExceeded
from lera_flow.messages import Decoding
from lera_flow.router import Router, RouterSettings
from lera_flow.router.families import family_of
from lera_flow.router.router import provider_of
from tests.provider_fakes import ProviderFake, quota, rate_limited
from tests.router.builders import PNG, request

MODELS = {
    "openai": "openai/gpt-4o",
    "openai-compatible": "hosted_vllm/llava-1.6",
    "azure": "azure/lab-gpt4o",
    "anthropic": "anthropic/claude-sonnet-4-5",
    "gemini": "gemini/gemini-2.5-flash",
    "ollama": "ollama/llava",
    "ollama_chat": "ollama_chat/llava",
}
CANARIES = {
    "OPENAI_API_KEY": "sk-canary-openai-0123456789",
    "ANTHROPIC_API_KEY": "sk-ant-canary-0123456789",
    "GEMINI_API_KEY": "AIzaCanaryGemini0123456789abcdef",
    "AZURE_API_KEY": "canary-azure-0123456789",
}


def router(api_base: str, **values: object) -> Router:
    settings = {"cache_mode": "off", "api_base": api_base, "retries": 2, "backoff_initial_s": 0.01,
                "backoff_max_s": 0.02, "timeout_s": 10.0, "api_version": "2024-06-01", **values}
    return Router(RouterSettings(**settings))  # type: ignore[arg-type]


@pytest.fixture(params=list(MODELS))
def family(request: pytest.FixtureRequest) -> str:
    return str(request.param)


@pytest.fixture
def canaries(monkeypatch: pytest.MonkeyPatch) -> None:
    for name, value in CANARIES.items():
        monkeypatch.setenv(name, value)
    monkeypatch.delenv("AZURE_API_BASE", raising=False)


def test_image_text_and_settings_arrive_in_native_form(family: str, canaries: None) -> None:
    png = PNG + b"trailing bytes the server must see too"
    with ProviderFake(family, "locate('cyan block'), done()") as fake:
        completion = router(fake.url).complete(
            request(MODELS[family], text="Describe the cyan block.", with_image=True, png=png,
                    decoding=Decoding(max_tokens=321, temperature=0.25)))
    assert completion.text == "locate('cyan block'), done()"
    assert (completion.prompt_tokens, completion.completion_tokens) == (12, 5)
    (wire,) = fake.requests
    assert wire.images == [png]
    assert "Describe the cyan block." in wire.all_text() and "You help a robot." in wire.all_text()
    assert (wire.max_tokens, wire.temperature) == (321, 0.25)


def test_every_documented_api_base_form_reaches_the_endpoint(family: str, canaries: None) -> None:
    spec = family_of(provider_of(MODELS[family]) if family != "openai-compatible" else "hosted_vllm")
    assert spec is not None
    with ProviderFake(family, "ok") as fake:
        for form in spec.forms:
            url = form.replace("HOST", fake.host).replace("DEPLOYMENT", "lab-gpt4o")
            assert router(url).complete(request(MODELS[family])).text == "ok", url
        assert fake.other_requests == [] and len(fake.requests) == len(spec.forms)


def test_a_wrong_path_names_the_url_that_was_built(canaries: None) -> None:
    with ProviderFake("anthropic") as fake, pytest.raises(ProviderError) as caught:
        host = fake.host
        router(host + "/proxy").complete(request(MODELS["anthropic"]))
    assert f"{host}/proxy/v1/messages" in str(caught.value) and "lera-flow providers" in str(caught.value)


def test_each_family_waits_for_its_own_429_delay(family: str, canaries: None) -> None:
    with ProviderFake(family, "ok") as fake:
        fake.enqueue(rate_limited(0.6))
        completion = router(fake.url).complete(request(MODELS[family]))
    first, second = fake.requests
    assert completion.text == "ok" and completion.attempts == 2
    assert second.at - first.at >= 0.6  # the backoff alone is at most 0.02 s


def test_gemini_retry_delay_in_the_body_is_honoured(canaries: None) -> None:
    with ProviderFake("gemini", "ok") as fake:
        fake.enqueue(rate_limited(1.0), rate_limited(1.0))
        started = time.monotonic()
        router(fake.url).complete(request(MODELS["gemini"]))
    gaps = [b.at - a.at for a, b in zip(fake.requests, fake.requests[1:])]
    assert len(gaps) == 2 and min(gaps) >= 1.0 and time.monotonic() - started >= 2.0


@pytest.mark.parametrize("family", ["openai", "anthropic", "azure"])
def test_quota_is_not_retried_and_says_why(family: str, canaries: None) -> None:
    with ProviderFake(family, "ok") as fake:
        fake.enqueue(quota())
        with pytest.raises(QuotaExceeded) as caught:
            router(fake.url, retries=5).complete(request(MODELS[family]))
    assert len(fake.requests) == 1
    message = str(caught.value)
    assert "quota or billing" in message and "a retry will not help" in message and "\n" not in message


def test_no_provider_key_reaches_another_host(family: str, canaries: None) -> None:
    with ProviderFake(family, "ok") as fake:
        router(fake.url).complete(request(MODELS[family], with_image=True))
    (wire,) = fake.requests
    seen = repr(wire.headers) + repr(wire.query)
    for canary in CANARIES.values():
        assert canary not in seen


def test_a_named_variable_carries_the_key_in_the_familys_own_header(
    family: str, canaries: None, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("LAB_KEY", "lab-secret-0123456789")
    with ProviderFake(family, "ok") as fake:
        router(fake.url, api_key_env="LAB_KEY").complete(request(MODELS[family]))
    (wire,) = fake.requests
    carried = {
        "anthropic": wire.headers.get("x-api-key"),
        "azure": wire.headers.get("api-key"),
        "gemini": (wire.query.get("key") or [None])[0] or wire.headers.get("x-goog-api-key"),
    }.get(family, (wire.headers.get("authorization") or "").removeprefix("Bearer "))
    assert carried == "lab-secret-0123456789"


def test_an_unset_key_variable_is_a_one_line_usage_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("LAB_KEY", raising=False)
    with ProviderFake("openai") as fake, pytest.raises(AuthenticationError, match="--api-key-env LAB_KEY"):
        router(fake.url, api_key_env="LAB_KEY", retries=0).complete(request(MODELS["openai"]))
    assert fake.requests == []


def test_the_providers_own_host_still_gets_its_key(monkeypatch: pytest.MonkeyPatch) -> None:
    """Azure's key goes to the user's resource (AZURE_API_BASE names it)."""
    monkeypatch.setenv("AZURE_API_KEY", CANARIES["AZURE_API_KEY"])
    with ProviderFake("azure", "ok") as fake:
        monkeypatch.setenv("AZURE_API_BASE", fake.host)
        router(fake.url).complete(request(MODELS["azure"]))
    (wire,) = fake.requests
    assert wire.headers.get("api-key") == CANARIES["AZURE_API_KEY"]
    assert wire.query.get("api-version") == ["2024-06-01"]


def test_azure_api_version_from_the_variable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("AZURE_API_VERSION", "2024-10-21")
    with ProviderFake("azure", "ok") as fake:
        Router(RouterSettings(cache_mode="off", api_base=fake.url, retries=0)).complete(request(MODELS["azure"]))
    assert fake.requests[0].query.get("api-version") == ["2024-10-21"]



def test_a_stage_that_failed_counts_the_attempts_it_made(canaries: None) -> None:
    from lera_flow.pipeline.api import replan_result

    with ProviderFake("openai", rate_limited(0.01)) as fake:
        result = replan_result(instruction="put the cyan block in the red bowl", image=PNG,
                               plan="locate('cyan block'), done()", failed_action="locate('cyan block')", model=MODELS["openai"],
                               router=router(fake.url, retries=3))
    assert result.failure is not None and result.failure.kind == "provider_error"
    (look,) = result.stages
    assert look.provider_attempts == 4 == len(fake.requests) and look.attempts == 0
