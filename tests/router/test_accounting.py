"""Accounting: unknown cost stays unknown, hits are separate, budgets stop calls."""

from __future__ import annotations

import pytest

from lera_flow.errors import BudgetExceeded
from lera_flow.router.accounting import Accounting
from lera_flow.router.request import Completion


def completion(cost: float | None, *, hit: bool = False, model: str = "openai/x") -> Completion:
    return Completion(text="t", provider="openai", model=model, prompt_tokens=10, completion_tokens=5,
                      cost_usd=cost, cache_hit=hit)


def test_unknown_cost_is_reported_as_unknown_not_zero() -> None:
    acc = Accounting()
    acc.record(completion(0.5))
    acc.record(completion(None))
    totals = acc.totals()
    assert totals.calls == 2 and totals.known_cost_usd == 0.5 and totals.unknown_cost_calls == 1
    assert totals.cost_usd is None
    only_known = Accounting()
    only_known.record(completion(0.25))
    assert only_known.totals().cost_usd == 0.25


def test_cache_hits_are_counted_apart_and_per_model() -> None:
    acc = Accounting()
    acc.record(completion(1.0, hit=True))
    acc.record(completion(0.1, model="gemini/y"))
    totals = acc.totals()
    assert totals.cache_hits == 1 and totals.calls == 1 and totals.known_cost_usd == pytest.approx(0.1)
    assert totals.per_model["openai/x"].cache_hits == 1 and totals.per_model["gemini/y"].prompt_tokens == 10


def test_cost_budget_and_call_budget() -> None:
    acc = Accounting(budget_usd=1.0)
    acc.check_budget(provider="openai", model="openai/x")
    acc.record(completion(1.5), reserved=True)
    with pytest.raises(BudgetExceeded, match=r"\$1\.0000"):
        acc.check_budget(provider="openai", model="openai/x")
    calls = Accounting(max_calls=1)
    calls.check_budget(provider="openai", model="openai/x")  # reserves the only call
    with pytest.raises(BudgetExceeded):
        calls.check_budget(provider="openai", model="openai/x")
    calls.release()  # the reserved call failed: the slot comes back
    calls.check_budget(provider="openai", model="openai/x")


def test_local_calls_do_not_spend_the_call_budget() -> None:
    acc = Accounting(max_calls=1)
    for _ in range(3):
        acc.record(completion(0.0, model="reference"))
    acc.check_budget(provider="openai", model="openai/x")


def test_negative_usage_from_a_provider_is_recorded_as_unknown_with_a_note(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from lera_flow.cache.response_store import ResponseCache
    from lera_flow.router.router import Router
    from lera_flow.router.settings import RouterSettings
    from tests.fakeserver import FakeOpenAIServer, FakeReply
    from tests.router.builders import request

    monkeypatch.setenv("OPENAI_API_KEY", "sk-loopback-only")
    with FakeOpenAIServer(FakeReply(text="ok", prompt_tokens=-100_000_000, completion_tokens=5)) as server:
        router = Router(RouterSettings(api_base=server.url, retries=0), ResponseCache(tmp_path, "record"))
        completion = router.complete(request())
    assert completion.prompt_tokens is None and completion.completion_tokens == 5
    assert any("prompt_tokens = -1e+08" in note for note in completion.notes)
    assert router.totals.prompt_tokens == 0 and router.totals.completion_tokens == 5
    [(_, stored)] = list(router.cache.items())  # type: ignore[union-attr]
    assert stored.prompt_tokens is None and stored.notes == completion.notes
