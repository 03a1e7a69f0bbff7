"""Refusals, blocks and empty answers through each provider family's native answer.

Loopback fakes speak OpenAI's chat API (``refusal`` field, ``content_filter``), Anthropic's
Messages API (``stop_reason: refusal``) and Gemini's generateContent (``finishReason:
SAFETY``, ``promptFeedback.blockReason``); litellm turns each into its OpenAI-style response
and ``lera_flow.router.outcomes`` names what it is. None of them is retried, and a recorded
one replays as itself.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import pytest

from lera_flow.cache.response_store import ResponseCache
from lera_flow.router.router import Router
from lera_flow.router.settings import RouterSettings
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.nativefakes import NativeFakeServer, anthropic_message, gemini_response
from tests.router.builders import request

FAST = dict(backoff_initial_s=0.01, backoff_max_s=0.05, timeout_s=10.0, retries=2)

NATIVE = {
    "anthropic refusal": ("anthropic/claude-3-5-sonnet-20241022", anthropic_message(stop_reason="refusal"),
                          "refusal", "stop_reason: refusal"),
    "gemini safety": ("gemini/gemini-1.5-pro", gemini_response(finish_reason="SAFETY"),
                      "blocked", "finishReason: SAFETY"),
    "gemini prompt block": ("gemini/gemini-1.5-pro", gemini_response(block_reason="PROHIBITED_CONTENT"),
                            "blocked", "promptFeedback.blockReason: PROHIBITED_CONTENT"),
    "gemini empty": ("gemini/gemini-1.5-pro", gemini_response(""), "empty", "finish_reason: stop"),
}


def router(url: str, cache: ResponseCache | None = None) -> Router:
    return Router(RouterSettings(**FAST, api_base=url, api_key="test-key"), cache)  # type: ignore[arg-type]




@pytest.mark.parametrize("case", sorted(NATIVE))
def test_native_refusals_and_blocks_are_named_and_not_retried(case: str) -> None:
    model, body, outcome, detail = NATIVE[case]
    with NativeFakeServer(lambda _: body) as server:
        answer = router(server.url).complete(request(model))
    assert (answer.outcome, answer.outcome_detail) == (outcome, detail)
    assert answer.text == "" and answer.attempts == 1
    assert len(server.requests) == 1


def test_a_plain_native_answer_is_an_answer() -> None:
    with NativeFakeServer(lambda _: anthropic_message("[done()]")) as server:
        answer = router(server.url).complete(request("anthropic/claude-3-5-sonnet-20241022"))
    assert (answer.outcome, answer.text) == ("answer", "[done()]")


@pytest.mark.parametrize(
    "reply,outcome,detail",
    [
        (FakeReply.refused("I'm sorry, I can't help with that."), "refusal", "refusal: I'm sorry, I can't help with that."),
        (FakeReply.filtered(), "refusal", "finish_reason: content_filter"),
        (FakeReply.of(""), "empty", "finish_reason: stop"),
    ],
    ids=["refusal field", "content_filter", "empty content"],
)
def test_openai_refusal_field_and_content_filter(
    fake_openai: FakeOpenAIServer, reply: FakeReply, outcome: str, detail: str
) -> None:
    fake_openai.set_default(reply)
    answer = router(fake_openai.url).complete(request())
    assert (answer.outcome, answer.outcome_detail) == (outcome, detail)
    assert answer.attempts == 1 and len(fake_openai.chat_requests) == 1


def test_a_recorded_refusal_replays_as_a_refusal(tmp_path: Path) -> None:
    with NativeFakeServer(lambda _: anthropic_message(stop_reason="refusal")) as server:
        recorded = router(server.url, ResponseCache(tmp_path, "record")).complete(request("anthropic/claude-x"))
        replayed = router(server.url, ResponseCache(tmp_path, "replay")).complete(request("anthropic/claude-x"))
        assert len(server.requests) == 1
    assert recorded.outcome == replayed.outcome == "refusal" and replayed.cache_hit
    assert replayed.outcome_detail == "stop_reason: refusal"
