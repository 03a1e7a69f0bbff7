"""Router behaviour against the loopback fake server, through litellm as a user calls it."""

from __future__ import annotations

import threading
import time

import pytest

from lera_flow.errors import (
    AuthenticationError,
    BadResponseError,
    BudgetExceeded,
    ProviderTimeout,
    ProviderUnavailable,
    RateLimitError,
    UsageError,
)
from lera_flow.router import ConcurrencyLimits, Router, RouterSettings, ScriptedProvider, provider_of
from lera_flow.router.reference import REFERENCE_LABEL
from lera_flow.messages import ReferenceHints
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.router.builders import request

FAST = dict(backoff_initial_s=0.01, backoff_max_s=0.05, timeout_s=5.0)


def router_for(server: FakeOpenAIServer, **settings: object) -> Router:
    values = {**FAST, "api_base": server.url, "api_key": "sk-test-router", **settings}
    return Router(RouterSettings(**values))  # type: ignore[arg-type]


def test_completion_through_litellm_reports_tokens_and_unknown_cost(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.enqueue(FakeReply(text="A cyan block lies on the table.", prompt_tokens=30, completion_tokens=9))
    router = router_for(fake_openai)
    out = router.complete(request(with_image=True))
    assert out.text == "A cyan block lies on the table."
    assert (out.prompt_tokens, out.completion_tokens) == (30, 9)
    assert out.cost_usd is None  # a local model litellm cannot price: unknown, not 0
    assert out.provider == "openai" and out.attempts == 1 and not out.cache_hit
    sent = fake_openai.chat_requests[0]
    assert sent.body["model"] == "fake-vlm"
    assert sent.headers["authorization"] == "Bearer sk-test-router"
    urls = sent.image_urls()
    assert len(urls) == 1 and urls[0].startswith("data:image/png;base64,")
    assert "Describe the scene." in sent.all_text()
    totals = router.totals
    assert totals.calls == 1 and totals.unknown_cost_calls == 1 and totals.cost_usd is None
    assert totals.prompt_tokens == 30 and totals.per_model["openai/fake-vlm"].completion_tokens == 9


def test_known_cost_is_summed_and_budget_stops_new_calls(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(FakeReply(text="ok", prompt_tokens=1000, completion_tokens=1000))
    router = router_for(fake_openai, budget_usd=0.000001)
    first = router.complete(request("openai/gpt-4o"))
    assert first.cost_usd is not None and first.cost_usd > 0
    from lera_flow.router.litellm_provider import import_litellm

    # litellm's own price of these tokens (the provider reads the price litellm attached)
    prompt_usd, completion_usd = import_litellm().cost_per_token(model="gpt-4o", prompt_tokens=1000,
                                                                  completion_tokens=1000)
    assert first.cost_usd == pytest.approx(prompt_usd + completion_usd)
    assert router.totals.cost_usd == pytest.approx(first.cost_usd)
    with pytest.raises(BudgetExceeded) as err:
        router.complete(request("openai/gpt-4o", text="another"))
    assert "budget" in str(err.value) and "openai/gpt-4o" in str(err.value)
    assert len(fake_openai.chat_requests) == 1  # no call was made past the budget


def test_call_budget_stops_before_the_call(fake_openai: FakeOpenAIServer) -> None:
    router = router_for(fake_openai, max_calls=2)
    router.complete(request(text="1"))
    router.complete(request(text="2"))
    with pytest.raises(BudgetExceeded):
        router.complete(request(text="3"))
    assert len(fake_openai.chat_requests) == 2


def test_rate_limit_waits_at_least_retry_after_then_succeeds(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.enqueue(FakeReply.rate_limited(retry_after=1.0), FakeReply.of("after the wait"))
    router = router_for(fake_openai, retries=2)
    started = time.monotonic()
    out = router.complete(request())
    elapsed = time.monotonic() - started
    assert out.text == "after the wait" and out.attempts == 2
    requests = fake_openai.chat_requests
    assert len(requests) == 2
    assert requests[1].at - requests[0].at >= 1.0  # the server's Retry-After is a lower bound
    assert elapsed >= 1.0


def test_rate_limit_after_all_retries_is_a_rate_limit_error(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(FakeReply.rate_limited(retry_after=0.05))
    with pytest.raises(RateLimitError) as err:
        router_for(fake_openai, retries=1).complete(request())
    assert err.value.retryable and len(fake_openai.chat_requests) == 2


def test_retry_after_longer_than_allowed_fails_at_once(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(FakeReply.rate_limited(retry_after=3600))
    with pytest.raises(RateLimitError):
        router_for(fake_openai, retries=3, max_retry_after_s=10).complete(request())
    assert len(fake_openai.chat_requests) == 1


def test_repeated_server_errors_end_in_provider_error_after_the_retries(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(FakeReply.server_error(500))
    with pytest.raises(ProviderUnavailable) as err:
        router_for(fake_openai, retries=2).complete(request())
    assert len(fake_openai.chat_requests) == 3  # 1 attempt + 2 retries
    message = str(err.value)
    assert "openai" in message and "openai/fake-vlm" in message and "a retry may help" in message


def test_server_error_then_success_is_retried(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.enqueue(FakeReply.server_error(503), FakeReply.server_error(502), "fine")
    out = router_for(fake_openai, retries=3).complete(request())
    assert out.text == "fine" and out.attempts == 3


def test_timeout_is_a_provider_timeout_not_a_hang(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(FakeReply.hang(20.0))
    with pytest.raises(ProviderTimeout) as err:
        router_for(fake_openai, retries=1, timeout_s=0.5).complete(request())
    assert err.value.retryable
    assert len(fake_openai.chat_requests) == 2


def test_connection_reset_is_unavailable_and_retried(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.enqueue(FakeReply.reset(), "recovered")
    assert router_for(fake_openai, retries=1).complete(request()).text == "recovered"
    fake_openai.set_default(FakeReply.reset())
    with pytest.raises(ProviderUnavailable):
        router_for(fake_openai, retries=0).complete(request(text="again"))


def test_malformed_json_is_a_bad_response(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(FakeReply.malformed())
    with pytest.raises(BadResponseError):
        router_for(fake_openai, retries=1).complete(request())
    assert len(fake_openai.chat_requests) == 2


def test_bad_credentials_are_not_retried_and_never_shown(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(FakeReply.unauthorized())
    with pytest.raises(AuthenticationError) as err:
        router_for(fake_openai, retries=3, api_key="sk-DISTINCTIVE-4242").complete(request())
    assert len(fake_openai.chat_requests) == 1
    assert "sk-DISTINCTIVE-4242" not in str(err.value) and "fake-vlm" in str(err.value)
    assert not err.value.retryable


def test_refused_connection_is_unavailable() -> None:
    server = FakeOpenAIServer().start()
    url = server.url
    server.stop()
    router = Router(RouterSettings(api_base=url, api_key="x", retries=0, **FAST))  # type: ignore[arg-type]
    with pytest.raises(ProviderUnavailable):
        router.complete(request())


def _in_flight_responder(delay: float):
    state = {"now": 0, "max": 0}
    lock = threading.Lock()

    def respond(_request: object) -> FakeReply:
        with lock:
            state["now"] += 1
            state["max"] = max(state["max"], state["now"])
        time.sleep(delay)
        with lock:
            state["now"] -= 1
        return FakeReply.of("ok")

    return respond, state


def _run_parallel(router: Router, n: int) -> None:
    errors: list[BaseException] = []

    def one(i: int) -> None:
        try:
            router.complete(request(text=f"call {i}"))
        except BaseException as exc:  # noqa: BLE001
            errors.append(exc)

    threads = [threading.Thread(target=one, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors


def test_concurrency_limit_per_provider(fake_openai: FakeOpenAIServer) -> None:
    respond, state = _in_flight_responder(0.15)
    fake_openai.set_default(respond)
    router_for(fake_openai).complete(request(text="warm up litellm"))
    _run_parallel(router_for(fake_openai, max_concurrency=2), 6)
    assert state["max"] == 2


def test_injected_shared_semaphore_bounds_calls(fake_openai: FakeOpenAIServer) -> None:
    import multiprocessing

    respond, state = _in_flight_responder(0.1)
    fake_openai.set_default(respond)
    with multiprocessing.Manager() as manager:
        shared = {"*": manager.BoundedSemaphore(1)}  # the kind of proxy worker processes share
        router = Router(
            RouterSettings(api_base=fake_openai.url, api_key="x", max_concurrency=8, **FAST),  # type: ignore[arg-type]
            limiter=ConcurrencyLimits(8, shared=shared),
        )
        _run_parallel(router, 4)
    assert state["max"] == 1


def test_provider_of_model_strings() -> None:
    assert provider_of("openai/gpt-4o") == "openai"
    assert provider_of("ollama/llava") == "ollama"
    assert provider_of("reference") == "reference"
    assert provider_of("scripted") == "scripted"


def test_scripted_replies_by_stage_and_exhaustion() -> None:
    scripted = ScriptedProvider({"look": ["scene 1"], "replan": ["p1", "p2"]})
    router = Router(providers={"scripted": scripted})
    assert router.complete(request("scripted", stage="look")).text == "scene 1"
    assert router.complete(request("scripted", stage="x", stage_spec="replan")).text == "p1"
    assert router.complete(request("scripted", stage="x", stage_spec="replan")).text == "p2"
    with pytest.raises(UsageError, match="ran out of replies"):
        router.complete(request("scripted", stage="look"))
    with pytest.raises(UsageError, match="no replies for stage"):
        router.complete(request("scripted", stage="explain", stage_spec="explain"))
    assert len(scripted.requests) == 5


def test_scripted_from_file_and_raising_reply(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "replies.yaml"
    path.write_text("- first\n- second\n")
    router = Router()
    assert router.complete(request(f"scripted/{path}")).text == "first"
    assert router.complete(request(f"scripted/{path}")).text == "second"
    boom = ProviderUnavailable("down", provider="scripted", model="scripted")
    router.register("scripted", ScriptedProvider([boom]))
    with pytest.raises(ProviderUnavailable):
        router.complete(request("scripted"))


HINTS = ReferenceHints(
    plan=("locate('cyan block')", "pick('cyan block')", "done()"),
    facts=("the cyan block lies on the table",),
    failure="the cyan block fell during transport",
)


def test_reference_answers_in_each_stage_format() -> None:
    router = Router()
    look = router.complete(request("reference", hints=HINTS))
    assert "cyan block lies on the table" in look.text and "fell during transport" in look.text
    explain = router.complete(request("reference", stage="explain", stage_spec="explain", hints=HINTS))
    assert "1. locate('cyan block')" in explain.text
    plan = router.complete(request("reference", stage="replan", stage_spec="replan", output="plan", hints=HINTS))
    assert plan.text == "[" + ", ".join(HINTS.plan) + "]"  # the Replan stage's canonical format
    assert plan.model_id == REFERENCE_LABEL and plan.cost_usd == 0.0


def test_reference_without_hints_is_a_clear_error() -> None:
    with pytest.raises(UsageError, match="privileged state"):
        Router().complete(request("reference"))


def test_hints_are_never_sent_to_a_real_provider(fake_openai: FakeOpenAIServer) -> None:
    router_for(fake_openai).complete(request(hints=HINTS))
    raw = fake_openai.chat_requests[0].raw
    assert b"fell during transport" not in raw and b"cyan block lies" not in raw


def test_litellm_is_not_imported_for_reference_scripted_or_replay(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from lera_flow.router import Router\n"
        "from lera_flow.cache import ResponseCache\n"
        "from lera_flow.errors import CacheMiss\n"
        "from tests.router.builders import request\n"
        "from lera_flow.messages import ReferenceHints\n"
        "h = ReferenceHints(plan=('done()',))\n"
        f"r = Router(cache=ResponseCache({str(tmp_path)!r}, 'replay'))\n"
        "try:\n    r.complete(request())\nexcept CacheMiss:\n    pass\n"
        f"Router(cache=ResponseCache({str(tmp_path)!r}, 'record')).complete(request('reference', hints=h))\n"
        "print('litellm' in sys.modules)\n"
    )
    root = str(__import__("pathlib").Path(__file__).resolve().parents[2])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root, check=True)
    assert out.stdout.strip() == "False"


def test_missing_key_is_an_authentication_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(AuthenticationError):
        Router(RouterSettings(retries=2, **FAST)).complete(request("openai/gpt-4o"))  # type: ignore[arg-type]


def test_local_server_needs_no_key(fake_openai: FakeOpenAIServer, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    fake_openai.enqueue("keyless")
    router = Router(RouterSettings(api_base=fake_openai.url, **FAST))  # type: ignore[arg-type]
    assert router.complete(request()).text == "keyless"
