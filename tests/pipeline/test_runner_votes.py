"""Stages that draw several answers and vote; independent stages in flight at once."""

from __future__ import annotations

import itertools
import threading
from pathlib import Path

import pytest

from lera_flow.cache import ResponseCache
from lera_flow.errors import PlanError
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.pipeline.runner import run_pipeline
from lera_flow.router import Router, RouterSettings, ScriptedProvider
from tests.evaluation.independent import strip_timing
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.pipeline.test_runner import EXPECTED, GOOD_PLAN, fake_router, inputs

STILL_HOLDING = "[place('red bowl'), done()]"
STALE_PICK = "[pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
WRONG_BLOCK = "[locate('pink block'), pick('pink block'), locate('red bowl'), place('red bowl'), done()]"


def scripted_vote(*replies: str, vote: str = "majority", reasks: int = 0):  # type: ignore[no-untyped-def]
    pipeline = load_pipeline("ra-vote", default_model="scripted",
                             overrides=[f"stages.replan.vote={vote}", f"stages.replan.reasks={reasks}",
                                        f"stages.replan.samples={len(replies)}"])
    scripted = ScriptedProvider({"replan": list(replies)})
    return pipeline, scripted, Router(providers={"scripted": scripted})


def test_majority_keeps_every_sample_and_says_it_overruled_the_first() -> None:
    pipeline, scripted, router = scripted_vote(STILL_HOLDING, GOOD_PLAN, "no plan here", GOOD_PLAN, STALE_PICK)
    result = run_pipeline(pipeline, inputs(), router)
    assert result.ok and result.plan == EXPECTED
    record = result.stages[-1]
    assert [r.draw for r in scripted.requests] == [0, 1, 2, 3, 4]
    assert [s.draw for s in record.samples] == [0, 1, 2, 3, 4]
    assert [s.plan is not None for s in record.samples] == [True, True, False, True, True]
    assert record.samples[2].parse_errors and record.samples[2].plan is None
    assert record.vote is not None and record.vote.chosen == 1 and record.vote.agreeing == 2
    assert record.vote.parsed == 4 and record.vote.overruled_first
    assert record.attempts == 5 and record.cost_usd == 0.0 and record.raw_output == GOOD_PLAN
    # validity is recorded for every parsed sample, from the state after the dropped block
    assert [s.valid for s in record.samples] == [False, True, False, True, False]


def test_a_vote_that_agrees_with_the_first_answer_does_not_overrule_it() -> None:
    pipeline, _, router = scripted_vote(GOOD_PLAN, STILL_HOLDING, GOOD_PLAN)
    vote = run_pipeline(pipeline, inputs(), router).stages[-1].vote
    assert vote is not None and vote.chosen == 0 and not vote.overruled_first


def test_first_valid_and_majority_valid_skip_plans_the_validator_refuses() -> None:
    replies = (STILL_HOLDING, STILL_HOLDING, STALE_PICK, GOOD_PLAN, WRONG_BLOCK)
    for vote, chosen in (("majority", 0), ("first_valid", 3), ("majority_valid", 3)):
        pipeline, _, router = scripted_vote(*replies, vote=vote)
        record = run_pipeline(pipeline, inputs(), router).stages[-1]
        assert record.vote is not None and record.vote.chosen == chosen, vote
        assert record.vote.valid == 2 and not record.vote.fallback


def test_zero_parseable_answers_end_the_replan_as_one_bad_answer_does() -> None:
    pipeline, _, router = scripted_vote("x", "y", "z", reasks=1)
    router = Router(providers={"scripted": ScriptedProvider(["[jump('cyan block')]", "dance()"], cycle=True)})
    result = run_pipeline(pipeline, inputs(), router)
    assert not result.ok and result.failure is not None and result.failure.kind == "invalid_plan"
    assert result.failure.error == "PlanError" and "none of the 3 samples" in result.failure.message
    record = result.stages[-1]
    assert record.attempts == 3 * 2 and all(s.attempts == 2 and len(s.parse_errors) == 2 for s in record.samples)
    assert record.vote is not None and record.vote.chosen is None and record.vote.parsed == 0
    router = Router(providers={"scripted": ScriptedProvider(["[jump('cyan block')]"], cycle=True)})
    with pytest.raises(PlanError):
        run_pipeline(pipeline, inputs(), router, raise_errors=True)


def test_a_re_asked_sample_counts_all_its_calls() -> None:
    scripted = ScriptedProvider({"replan": ["garbage", GOOD_PLAN, GOOD_PLAN, GOOD_PLAN]})
    pipeline = load_pipeline("ra-vote", default_model="scripted", overrides=["stages.replan.samples=3"])
    record = run_pipeline(pipeline, inputs(), Router(providers={"scripted": scripted})).stages[-1]
    assert record.attempts == 4 and [s.attempts for s in record.samples] == [2, 1, 1]
    assert [r.draw for r in scripted.requests] == [0, 0, 1, 2]


def test_a_seeded_stage_sends_another_seed_for_each_sample() -> None:
    pipeline = load_pipeline("ra-vote", default_model="scripted",
                             overrides=["stages.replan.decoding.seed=7", "stages.replan.samples=3"])
    scripted = ScriptedProvider({"replan": [GOOD_PLAN] * 3})
    run_pipeline(pipeline, inputs(), Router(providers={"scripted": scripted}))
    assert [r.decoding.seed for r in scripted.requests] == [7, 8, 9]


def cycling(*texts: str, delay_s: float = 0.0):  # type: ignore[no-untyped-def]
    """A server that answers plan prompts with ``texts`` in turn, prose otherwise."""
    turn = itertools.cycle(texts)
    lock = threading.Lock()

    def reply(request):  # type: ignore[no-untyped-def]
        if "New plan" in request.all_text() or "new plan" in request.all_text():
            with lock:
                return FakeReply.of(f"New plan:\n{next(turn)}", delay_s=delay_s)
        return FakeReply.of("The cyan block fell next to the red bowl.", delay_s=delay_s)

    return reply


def test_record_then_replay_of_a_vote_is_identical_sample_by_sample(tmp_path: Path) -> None:
    pipeline = load_pipeline("ra-vote", default_model="openai/fake-vlm")
    with FakeOpenAIServer(cycling(STILL_HOLDING, GOOD_PLAN, STALE_PICK, GOOD_PLAN, WRONG_BLOCK)) as server:
        recorded = run_pipeline(pipeline, inputs(), fake_router(server, ResponseCache(tmp_path, "record")))
        assert len(server.chat_requests) == 5  # five distinct calls, though the prompt is the same
        url = server.url  # the address is part of a call's identity; nothing listens there after
    cache = ResponseCache(tmp_path, "replay")
    assert len({s.raw_output for s in recorded.stages[-1].samples}) == 4
    replayed = run_pipeline(pipeline, inputs(), Router(RouterSettings(api_base=url,
                                                                      retries=0), cache))
    assert all(s.cache_hit for s in replayed.stages[-1].samples)

    def answers(result):  # type: ignore[no-untyped-def]
        return [{k: v for k, v in s.items() if k != "cache_hit"}
                for s in strip_timing(result.model_dump(mode="json"))["stages"][-1]["samples"]]

    assert answers(replayed) == answers(recorded) and replayed.plan == recorded.plan
    assert replayed.stages[-1].vote == recorded.stages[-1].vote


def test_samples_are_in_flight_at_once_within_the_run_limit() -> None:
    pipeline = load_pipeline("ra-vote", default_model="openai/fake-vlm")
    for limit, peak in ((8, 5), (2, 2)):
        with FakeOpenAIServer(cycling(GOOD_PLAN, delay_s=0.3)) as server:
            result = run_pipeline(pipeline, inputs(), fake_router(server, None, max_concurrency=limit))
            assert result.ok and server.peak_in_flight == peak


def test_two_independent_looks_overlap_and_record_what_a_sequential_run_records() -> None:
    pipeline = load_pipeline("lera-two-looks", default_model="openai/fake-vlm")
    results = {}
    for limit in (1, 8):
        with FakeOpenAIServer(cycling(GOOD_PLAN, delay_s=0.3)) as server:
            results[limit] = run_pipeline(pipeline, inputs(), fake_router(server, None, max_concurrency=limit))
            assert server.peak_in_flight == (2 if limit > 1 else 1)
            first_two = server.chat_requests[:2]
            images = [bool(r.image_urls()) for r in first_two]
            assert images == [True, True]  # both Looks were asked before Explain
    assert results[8].ok
    assert strip_timing(results[8].model_dump(mode="json")) == strip_timing(results[1].model_dump(mode="json"))
    assert [s.stage for s in results[8].stages] == ["look", "look_plus", "explain", "replan"]


def test_a_provider_failure_of_one_sample_fails_the_stage() -> None:
    from lera_flow.errors import ProviderUnavailable

    pipeline = load_pipeline("ra-vote", default_model="scripted", overrides=["stages.replan.samples=3"])
    scripted = ScriptedProvider({"replan": [GOOD_PLAN, ProviderUnavailable("down", provider="scripted",
                                                                              model="scripted"), GOOD_PLAN]})
    result = run_pipeline(pipeline, inputs(), Router(providers={"scripted": scripted}))
    assert result.failure is not None and result.failure.kind == "provider_error"
    assert len(scripted.requests) == 3 and result.stages[-1].vote is not None


def test_each_draw_names_its_sample_in_draw_order_whatever_finishes_first() -> None:
    from lera_flow.cache.keys import EpisodeCalls

    pipeline = load_pipeline("ra-vote", default_model="openai/fake-vlm", overrides=["stages.replan.reasks=1"])
    with FakeOpenAIServer(cycling("garbage", GOOD_PLAN, GOOD_PLAN, delay_s=0.05)) as server:
        router = fake_router(server, None, max_concurrency=8)
        requests = []
        complete = router.complete
        router.complete = lambda request: (requests.append(request), complete(request))[1]  # type: ignore[method-assign]
        run_pipeline(pipeline, inputs(), router, episode=EpisodeCalls("tabletop", 1, 0))
    by_draw: dict[int, list[int]] = {}
    for request in requests:
        assert request.sample is not None and request.sample.stage == "replan"
        by_draw.setdefault(request.draw, []).append(request.sample.ordinal)
    # each draw counts its own calls (a re-ask is the next one), whichever draw's call came first
    assert sorted(by_draw) == [0, 1, 2, 3, 4]
    assert all(ordinals == list(range(len(ordinals))) for ordinals in by_draw.values())
    assert len(requests) > 5


def test_max_calls_stops_the_samples_past_it() -> None:
    pipeline = load_pipeline("ra-vote", default_model="openai/fake-vlm")
    with FakeOpenAIServer(cycling(GOOD_PLAN)) as server:
        result = run_pipeline(pipeline, inputs(), fake_router(server, None, max_calls=3))
        assert len(server.chat_requests) == 3
    assert result.failure is not None and result.failure.kind == "budget_exceeded"
    record = result.stages[-1]
    assert record.attempts == 3 and sum(s.plan is not None for s in record.samples) == 3
    assert record.prompt_tokens == 3 * 11  # the two refused samples made no call: not unknown


def test_refusals_from_every_sample_end_the_replan_as_one_refusal_does() -> None:
    refusal = "I'm sorry, but I can't help with that."
    pipeline, _, router = scripted_vote(refusal, refusal, refusal)
    result = run_pipeline(pipeline, inputs(), router)
    assert result.failure is not None and result.failure.kind == "refusal"
    record = result.stages[-1]
    assert all(s.outcomes and s.plan is None for s in record.samples) and len(record.outcomes) == 3
    pipeline, _, router = scripted_vote(refusal, GOOD_PLAN, GOOD_PLAN)
    voted = run_pipeline(pipeline, inputs(), router)
    assert voted.ok and voted.stages[-1].vote.overruled_first  # type: ignore[union-attr]


def test_a_stage_that_does_not_vote_is_written_as_before() -> None:
    from lera_flow.pipeline.result import StageRecord

    pipeline = load_pipeline("ra", default_model="scripted")
    plain = run_pipeline(pipeline, inputs(), Router(providers={"scripted": ScriptedProvider([GOOD_PLAN])}))
    dumped = plain.stages[-1].model_dump(mode="json")
    assert "samples" not in dumped and "vote" not in dumped
    assert StageRecord.model_validate(dumped) == plain.stages[-1]
    pipeline, _, router = scripted_vote(GOOD_PLAN, GOOD_PLAN)
    voted = run_pipeline(pipeline, inputs(), router).stages[-1]
    assert StageRecord.model_validate(voted.model_dump(mode="json")) == voted
