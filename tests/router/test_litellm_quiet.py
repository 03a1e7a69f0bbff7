"""litellm_quiet: lera-flow's calls skip litellm's pricing and success log, and cost what litellm prices."""

from __future__ import annotations

import threading
from typing import Any

import pytest

from lera_flow.router import Router, RouterSettings
from lera_flow.router.litellm_provider import import_litellm
from lera_flow.router.litellm_quiet import call_cost, is_quiet, quiet_call
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.router.builders import request


def router_for(server: FakeOpenAIServer) -> Router:
    return Router(RouterSettings(api_base=server.url, api_key="sk-test-quiet", timeout_s=5.0, cache_mode="off"))


def litellm_price(model: str, prompt_tokens: int, completion_tokens: int) -> float:
    prompt_usd, completion_usd = import_litellm().cost_per_token(
        model=model, prompt_tokens=prompt_tokens, completion_tokens=completion_tokens)
    return prompt_usd + completion_usd


def test_a_known_model_costs_what_litellm_prices_it(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(FakeReply(text="ok", prompt_tokens=1234, completion_tokens=567))
    out = router_for(fake_openai).complete(request("openai/gpt-4o-mini"))
    assert out.cost_usd == pytest.approx(litellm_price("gpt-4o-mini", 1234, 567), rel=1e-12)


def test_inside_a_quiet_call_litellm_does_not_price_the_response(fake_openai: FakeOpenAIServer) -> None:
    litellm = import_litellm()
    arguments: dict[str, Any] = dict(model="openai/gpt-4o-mini", messages=[{"role": "user", "content": "hi"}],
                                     api_base=fake_openai.url, api_key="sk-test-quiet", max_retries=0)
    loud = litellm.completion(**arguments)
    assert isinstance(loud._hidden_params["response_cost"], float)  # litellm prices a call of its own
    with quiet_call():
        assert is_quiet(litellm)
        quiet = litellm.completion(**arguments)
    assert quiet._hidden_params.get("response_cost") is None  # not priced by litellm: lera-flow does it once
    with quiet_call():
        assert call_cost(litellm, quiet, "openai/gpt-4o-mini") == pytest.approx(litellm_price("gpt-4o-mini", 11, 7))


def test_a_configured_callback_still_gets_its_log_and_cost(fake_openai: FakeOpenAIServer,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    litellm = import_litellm()
    seen: list[Any] = []
    done = threading.Event()

    def callback(kwargs: dict[str, Any], response: Any, start: Any, end: Any) -> None:
        seen.append(kwargs.get("response_cost"))
        done.set()

    monkeypatch.setattr(litellm, "success_callback", [callback])
    with quiet_call():
        assert not is_quiet(litellm)  # someone listens: litellm runs as usual
    out = router_for(fake_openai).complete(request("openai/gpt-4o-mini"))
    assert done.wait(10)
    assert seen == [pytest.approx(out.cost_usd)] and out.cost_usd and out.cost_usd > 0


def test_a_model_litellm_cannot_price_is_looked_up_once(fake_openai: FakeOpenAIServer,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    litellm = import_litellm()
    lookups: list[str] = []
    real = litellm.completion_cost

    def counted(*args: Any, **kwargs: Any) -> Any:
        lookups.append(str(kwargs.get("model")))
        return real(*args, **kwargs)

    monkeypatch.setattr(litellm, "completion_cost", counted)
    router = router_for(fake_openai)
    outs = [router.complete(request("openai/quiet-local-model", text=f"call {n}")) for n in range(3)]
    assert [o.cost_usd for o in outs] == [None, None, None]  # unknown, not 0
    assert lookups == ["openai/quiet-local-model"]


def test_the_cache_entry_a_gone_litellm_cache_leaves_is_no_listener(monkeypatch: pytest.MonkeyPatch) -> None:
    litellm = import_litellm()
    for name in ("callbacks", "service_callback"):
        monkeypatch.setattr(litellm, name, [])
    for name in ("success_callback", "_async_success_callback", "input_callback"):
        monkeypatch.setattr(litellm, name, ["cache"])  # what building a litellm.Cache leaves behind
    monkeypatch.setattr(litellm, "cache", None)
    with quiet_call():
        assert is_quiet(litellm)
    monkeypatch.setattr(litellm, "cache", object())  # a litellm cache in use: its callback must run
    with quiet_call():
        assert not is_quiet(litellm)
