"""Fault injection: a run of replans against a flaky server never loses or crashes a replan.

The fake server injects 429 + Retry-After, 500s, hangs past the timeout,
connection resets and malformed JSON on a fraction of calls. Every replan
ends as a plan or as a categorised failure, and a call budget stops new
calls cleanly.
"""

from __future__ import annotations

import random
from collections import Counter

from lera_flow.pipeline.examples import example_inputs
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.pipeline.runner import run_pipeline
from lera_flow.router import Router, RouterSettings
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.pipeline.test_runner import EXPECTED, vlm_reply

FAULTS = {
    "rate_limit": lambda: FakeReply.rate_limited(0.05),
    "server_error": lambda: FakeReply.server_error(500),
    "hang": lambda: FakeReply.hang(5.0),
    "reset": FakeReply.reset,
    "malformed": FakeReply.malformed,
}


def flaky(seed: int, fault_rate: float, injected: Counter):  # type: ignore[no-untyped-def]
    rng = random.Random(seed)

    def respond(request) -> FakeReply:  # type: ignore[no-untyped-def]
        if rng.random() < fault_rate:
            name = rng.choice(sorted(FAULTS))
            injected[name] += 1
            return FAULTS[name]()
        return vlm_reply(request)

    return respond


def settings(server: FakeOpenAIServer, **kw: object) -> RouterSettings:
    return RouterSettings(
        model="openai/fake-vlm", api_base=server.url, api_key="k", timeout_s=0.4, retries=1,  # type: ignore[arg-type]
        backoff_initial_s=0.01, backoff_max_s=0.02, **kw,
    )


def test_twenty_replans_under_faults_are_all_accounted_for(fake_openai: FakeOpenAIServer) -> None:
    injected: Counter = Counter()
    fake_openai.set_default(flaky(seed=6, fault_rate=0.3, injected=injected))
    pipeline = load_pipeline("lera", default_model="openai/fake-vlm")
    router = Router(settings(fake_openai))
    outcomes: Counter = Counter()
    completions = 0
    for episode in range(20):
        inputs = example_inputs().model_copy(update={"instruction": f"put the cyan block in the red bowl ({episode})"})
        result = run_pipeline(pipeline, inputs, router)
        completions += sum(s.attempts for s in result.stages)
        if result.ok:
            assert result.plan == EXPECTED
            outcomes["ok"] += 1
        else:
            assert result.failure is not None
            assert result.failure.kind == "provider_error", result.failure
            outcomes[result.failure.kind] += 1
    assert sum(outcomes.values()) == 20
    assert outcomes["ok"] >= 10 and outcomes["provider_error"] >= 1
    assert set(injected) == set(FAULTS)  # every kind of fault was exercised
    assert router.totals.calls == completions  # accounting agrees with the stage records
    print(f"faults injected: {dict(injected)}; outcomes: {dict(outcomes)}; "
          f"requests: {len(fake_openai.chat_requests)}")


def test_budget_stops_new_calls_cleanly(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(vlm_reply)
    pipeline = load_pipeline("lera", default_model="openai/fake-vlm")
    router = Router(settings(fake_openai, max_calls=7))
    kinds = [
        (run_pipeline(pipeline, example_inputs().model_copy(update={"instruction": f"task {i}"}), router).failure
         or "ok")
        for i in range(4)
    ]
    assert kinds[:2] == ["ok", "ok"]
    assert all(k != "ok" and k.kind == "budget_exceeded" for k in kinds[2:])  # type: ignore[union-attr]
    assert len(fake_openai.chat_requests) == 7 and router.totals.calls == 7
