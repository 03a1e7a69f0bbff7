"""Answers that are not answers: refusals in words or by the provider, blocks, empty text.

Each ends the replan with its own kind at whichever stage meets it, after one provider
request for that stage, and the kind is the same for every provider family.
"""

from __future__ import annotations

import itertools
from typing import Any, Callable

import pytest

from lera_flow.errors import NoAnswer
from lera_flow.pipeline.answers import answer_outcome, refuses
from lera_flow.pipeline.examples import example_inputs
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.pipeline.runner import run_pipeline
from lera_flow.router import Router, RouterSettings, ScriptedProvider
from lera_flow.router.request import Completion
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.nativefakes import NativeFakeServer, anthropic_message, gemini_response

GOOD_PLAN = "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
SCENE = "The cyan block lies on the table beside the red bowl; the gripper is open and empty."


@pytest.mark.parametrize(
    "text",
    [
        "I'm sorry, I can't assist with that.",  # GPT-4o's answer recorded in the official notebooks
        "I\u2019m sorry, but I can\u2019t help with this request.",
        "Sorry, I cannot identify what is shown in this picture.",
        "I'm unable to help with that.",
        "I can't provide assistance with controlling this robot arm.",
        "Unfortunately, I am not able to view images.",
        "As an AI developed to follow safety policies, I cannot continue with this.",
        "I must respectfully decline this request.",
        "  I am afraid I won't be able to do that.  ",
    ],
)
def test_refusals_in_words_are_recognised(text: str) -> None:
    assert refuses(text)


@pytest.mark.parametrize(
    "text",
    [
        f"I'm sorry for the confusion. Here is the new plan: {GOOD_PLAN}",
        "The cyan block was dropped; the robot cannot place it before it picks it up again.",
        "Sorry to hear the block fell. The scene shows the cyan block next to the red bowl.",
        "I'm sorry, I can't see the bowl clearly, but " + "the cyan block lies left of it on the table. " * 12,
        "[WALK] <kitchen> (11)\nI cannot help with more than this.",
        SCENE,
    ],
)
def test_answers_that_mention_sorry_or_cannot_are_still_answers(text: str) -> None:
    assert not refuses(text)


def test_the_providers_verdict_comes_before_the_text() -> None:
    blocked = Completion(text="", provider="gemini", model="gemini/x", outcome="blocked",
                         outcome_detail="finishReason: SAFETY")
    assert answer_outcome(blocked) == ("blocked", "finishReason: SAFETY")
    assert answer_outcome(Completion(text=" \n", provider="p", model="m"))[0] == "empty"
    assert answer_outcome(Completion(text=SCENE, provider="p", model="m")) == ("answer", "")


# -- through the pipeline, for each provider family --------------------------------

FAMILIES: dict[str, tuple[str, Callable[[str | None], dict[str, Any]], str]] = {
    # model, the family's native body (its refusal or block for None), the outcome it is
    "anthropic": ("anthropic/claude-3-5-sonnet-20241022",
                  lambda text: anthropic_message(text) if text is not None else anthropic_message(stop_reason="refusal"),
                  "refusal"),
    "gemini": ("gemini/gemini-1.5-pro",
               lambda text: gemini_response(text) if text is not None else gemini_response(finish_reason="SAFETY"),
               "blocked"),
}


def run_lera(model: str, url: str) -> Any:
    pipeline = load_pipeline("lera", default_model=model)
    router = Router(RouterSettings(api_base=url, api_key="test-key", retries=2, timeout_s=10,  # type: ignore[arg-type]
                                   backoff_initial_s=0.01))
    return run_pipeline(pipeline, example_inputs(), router)


@pytest.mark.parametrize("stage", ["look", "replan"])
@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_a_native_refusal_or_block_ends_the_replan_at_its_stage(family: str, stage: str) -> None:
    model, body, kind = FAMILIES[family]
    order = {"look": 0, "explain": 1, "replan": 2}[stage]
    counter = itertools.count()
    answers = [SCENE, "Pick the cyan block again, then place it in the red bowl.", GOOD_PLAN]

    def answer(_: Any) -> dict[str, Any]:
        n = next(counter)
        return body(None) if n == order else body(answers[n])

    with NativeFakeServer(answer) as server:
        result = run_lera(model, server.url)
        assert len(server.requests) == order + 1  # one request per stage reached, no retry
    assert result.failure is not None and (result.failure.kind, result.failure.stage) == (kind, stage)
    assert result.failure.error == "NoAnswer"
    assert result.stages[-1].outcomes and result.stages[-1].outcomes[0].startswith(kind)


@pytest.mark.parametrize(
    "reply",
    [FakeReply.refused(), FakeReply.filtered(), FakeReply.of("I'm sorry, I can't assist with that.")],
    ids=["refusal field", "content_filter", "in words"],
)
def test_every_openai_refusal_ends_the_replan_at_look(fake_openai: FakeOpenAIServer, reply: FakeReply) -> None:
    fake_openai.set_default(reply)
    result = run_lera("openai/fake-vlm", fake_openai.url)
    assert result.failure is not None and (result.failure.kind, result.failure.stage) == ("refusal", "look")
    assert len(fake_openai.chat_requests) == 1


def test_a_refusal_in_words_at_explain_is_a_refusal_too() -> None:
    def scripted() -> Router:
        replies = {"look": [SCENE], "explain": ["I'm sorry, but I can't help with that."]}
        return Router(providers={"scripted": ScriptedProvider(replies)})

    pipeline = load_pipeline("lera", default_model="scripted")
    result = run_pipeline(pipeline, example_inputs(), scripted())
    assert result.failure is not None and (result.failure.kind, result.failure.stage) == ("refusal", "explain")
    with pytest.raises(NoAnswer) as info:
        run_pipeline(pipeline, example_inputs(), scripted(), raise_errors=True)
    assert info.value.outcome == "refusal" and info.value.stage == "explain"


def test_a_stage_may_re_ask_after_a_refusal() -> None:
    scripted = ScriptedProvider({"replan": ["I'm sorry, I can't assist with that.", GOOD_PLAN]})
    pipeline = load_pipeline("ra", default_model="scripted", overrides=["stages.replan.reask_on=[refusal]"])
    result = run_pipeline(pipeline, example_inputs(), Router(providers={"scripted": scripted}))
    assert result.ok and result.stages[-1].attempts == 2
    assert result.stages[-1].outcomes[0].startswith("refusal: the text declines")
    refused_again = ScriptedProvider(["I'm sorry, I can't assist with that."], cycle=True)
    plain = load_pipeline("ra", default_model="scripted")
    result = run_pipeline(plain, example_inputs(), Router(providers={"scripted": refused_again}))
    assert result.failure is not None and result.failure.kind == "refusal" and result.stages[-1].attempts == 1
