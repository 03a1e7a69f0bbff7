"""The pipeline runner end to end: record/replay, re-asks, failures, every shipped pipeline."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from lera_flow import resources
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.cache import ResponseCache, export_cassette, import_cassette
from lera_flow.errors import CacheMiss, PlanError, ProviderUnavailable
from lera_flow.messages import Image, PrivilegedContext, ReferenceHints
from lera_flow.pipeline.examples import example_inputs
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.pipeline.result import ReplanInputs
from lera_flow.pipeline.runner import run_pipeline
from lera_flow.router import Router, RouterSettings, ScriptedProvider
from tests.fakeserver import FakeOpenAIServer, FakeReply

GOOD_PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
EXPECTED = Plan.of(
    [
        Action.of("locate", "cyan block"),
        Action.of("pick", "cyan block"),
        Action.of("locate", "red bowl"),
        Action.of("place", "red bowl"),
        Action.of("done"),
    ]
)
HINTS = ReferenceHints(
    plan=tuple(str(a) for a in EXPECTED),
    facts=("the cyan block lies on the table, left of the red bowl", "the gripper is empty"),
    failure="the cyan block slipped out of the gripper half-way to the red bowl",
)
PIPELINES = resources.available("pipelines")


def inputs(**update: object) -> ReplanInputs:
    if "hints" in update:  # what an environment hands the agent, opaque to the runner
        update["privileged"] = PrivilegedContext.of(update.pop("hints"))  # type: ignore[arg-type]
    return example_inputs().model_copy(update=update)


def vlm_reply(request) -> FakeReply:  # type: ignore[no-untyped-def]
    """A server that answers like a VLM: prose for text stages, a fenced plan for Replan."""
    text = request.all_text()
    if "New plan" in text or "new plan" in text:
        return FakeReply.of(f"Here is the corrected plan:\n```python\n[{GOOD_PLAN}]\n```")
    return FakeReply.of("The cyan block was dropped next to the red bowl; it must be picked again.")


def fake_router(server: FakeOpenAIServer, cache: ResponseCache | None, **kw: object) -> Router:
    settings = RouterSettings(
        api_base=server.url, api_key="sk-runner",  # type: ignore[arg-type]
        retries=0, timeout_s=5, **kw,
    )
    return Router(settings, cache)


def test_record_then_replay_without_server_is_identical(tmp_path: Path) -> None:
    pipeline = load_pipeline("lera", default_model="openai/fake-vlm")
    with FakeOpenAIServer(vlm_reply) as server:
        recorded = run_pipeline(pipeline, inputs(), fake_router(server, ResponseCache(tmp_path, "record")))
        calls = len(server.chat_requests)
        assert server.chat_requests[0].image_urls()[0].startswith("data:image/png;base64,")
        url = server.url
    assert recorded.ok and recorded.plan == EXPECTED and calls == 3
    assert [s.cache_hit for s in recorded.stages] == [False, False, False]
    replay_router = Router(
        RouterSettings(api_base=url, retries=0), ResponseCache(tmp_path, "replay")
    )
    replayed = run_pipeline(pipeline, inputs(), replay_router)
    assert replayed.plan == recorded.plan
    assert [s.raw_output for s in replayed.stages] == [s.raw_output for s in recorded.stages]
    assert [s.messages_sha256 for s in replayed.stages] == [s.messages_sha256 for s in recorded.stages]
    assert all(s.cache_hit for s in replayed.stages)
    assert replay_router.totals.calls == 0 and replay_router.totals.cache_hits == 3
    # Through a cassette: export, import into an empty cache, replay again.
    cassette = tmp_path / "cassettes" / "lera.jsonl"
    assert export_cassette(ResponseCache(tmp_path, "replay"), cassette) == 3
    fresh = ResponseCache(tmp_path / "fresh", "replay")
    assert import_cassette(fresh, cassette) == 3
    from_cassette = run_pipeline(pipeline, inputs(), Router(RouterSettings(api_base=url),
                                                            fresh))
    assert from_cassette.plan == recorded.plan and all(s.cache_hit for s in from_cassette.stages)


def test_replay_miss_on_one_changed_image_byte(tmp_path: Path) -> None:
    pipeline = load_pipeline("lera", default_model="openai/fake-vlm")
    with FakeOpenAIServer(vlm_reply) as server:
        run_pipeline(pipeline, inputs(), fake_router(server, ResponseCache(tmp_path, "record")))
    png = bytearray(example_inputs().image.png)  # type: ignore[union-attr]
    png[-20] ^= 0x01
    changed = inputs(image=Image(png=bytes(png)))
    router = Router(RouterSettings(), ResponseCache(tmp_path, "replay"))
    with pytest.raises(CacheMiss) as err:
        run_pipeline(pipeline, changed, router)
    assert err.value.stage == "look" and err.value.key in str(err.value) and "'look'" in str(err.value)


def test_replay_miss_on_a_changed_template(tmp_path: Path) -> None:
    pipeline = load_pipeline("ra", default_model="openai/fake-vlm")
    with FakeOpenAIServer(vlm_reply) as server:
        assert run_pipeline(pipeline, inputs(), fake_router(server, ResponseCache(tmp_path / "c", "record"))).ok
        url = server.url
    stages = tmp_path / "search" / "stages"
    shutil.copytree(resources.shipped_dir("stages"), stages)
    template = stages / "replan.j2"
    template.write_text(template.read_text().replace("Write a new plan", "Write a better plan"))
    edited = load_pipeline("ra", search_path=[str(tmp_path / "search")], default_model="openai/fake-vlm")
    router = Router(RouterSettings(api_base=url), ResponseCache(tmp_path / "c", "replay"))
    with pytest.raises(CacheMiss) as err:
        run_pipeline(edited, inputs(), router)
    assert err.value.stage == "replan"
    # The unchanged pipeline still replays.
    assert run_pipeline(pipeline, inputs(), router).plan == EXPECTED


def test_reask_feeds_the_parse_error_back() -> None:
    pipeline = load_pipeline("ra", default_model="scripted")
    scripted = ScriptedProvider({"replan": ["pick(the blue thing) and then maybe dance()", GOOD_PLAN]})
    result = run_pipeline(pipeline, inputs(), Router(providers={"scripted": scripted}))
    assert result.ok and result.plan == EXPECTED
    record = result.stages[-1]
    assert record.attempts == 2 and len(record.parse_errors) == 1 and record.raw_output == GOOD_PLAN
    first, second = scripted.requests
    assert len(second.messages) == len(first.messages) + 2
    assert second.messages[-2].role == "assistant" and "dance()" in second.messages[-2].text
    follow_up = second.messages[-1]
    assert follow_up.role == "user"
    error_text = record.parse_errors[0]
    assert error_text and error_text.split(": ", 1)[-1] in follow_up.text


def test_unparseable_after_all_reasks_is_an_invalid_plan_failure() -> None:
    pipeline = load_pipeline("ra", default_model="scripted")
    scripted = ScriptedProvider(["The cyan block lies next to the red bowl."], cycle=True)
    result = run_pipeline(pipeline, inputs(), Router(providers={"scripted": scripted}))
    replan_stage = next(s for s in pipeline.stages if s.id == "replan")
    assert not result.ok and result.failure is not None and result.failure.kind == "invalid_plan"
    assert result.stages[-1].attempts == replan_stage.reasks + 1
    with pytest.raises(PlanError):
        run_pipeline(pipeline, inputs(), Router(providers={"scripted": scripted}), raise_errors=True)


def test_provider_failure_and_budget_are_results_not_exceptions(fake_openai: FakeOpenAIServer) -> None:
    pipeline = load_pipeline("lera", default_model="openai/fake-vlm")
    fake_openai.set_default(FakeReply.server_error(500))
    result = run_pipeline(pipeline, inputs(), fake_router(fake_openai, None))
    assert result.failure is not None and result.failure.kind == "provider_error"
    assert "openai/fake-vlm" in result.failure.message and result.stages[0].stage == "look"
    fake_openai.set_default(vlm_reply)
    budget = run_pipeline(pipeline, inputs(), fake_router(fake_openai, None, max_calls=1))
    assert budget.failure is not None and budget.failure.kind == "budget_exceeded"
    assert [s.stage for s in budget.stages] == ["look", "explain"]
    with pytest.raises(ProviderUnavailable):
        fake_openai.set_default(FakeReply.server_error(500))
        run_pipeline(pipeline, inputs(), fake_router(fake_openai, None), raise_errors=True)


def test_records_carry_tokens_hashes_and_prompt_text(fake_openai: FakeOpenAIServer) -> None:
    fake_openai.set_default(vlm_reply)
    pipeline = load_pipeline("lera", default_model="openai/fake-vlm")
    result = run_pipeline(pipeline, inputs(), fake_router(fake_openai, None))
    look = result.stages[0]
    assert look.prompt_tokens == 11 and look.completion_tokens == 7 and look.cost_usd is None
    assert len(look.messages_sha256) == 64 and "[image" in look.prompt_text and "base64" not in look.prompt_text
    assert look.uses == "look" and look.model == "openai/fake-vlm"


@pytest.mark.parametrize("name", PIPELINES)
def test_shipped_pipeline_runs_with_reference(name: str) -> None:
    pipeline = load_pipeline(name, default_model="reference")
    result = run_pipeline(pipeline, inputs(hints=HINTS), Router(RouterSettings()))
    assert result.ok and result.plan == EXPECTED, result.failure
    assert [s.stage for s in result.stages] == [s.id for s in pipeline.stages]
    assert all(s.cost_usd == 0.0 for s in result.stages)


@pytest.mark.parametrize("name", PIPELINES)
def test_shipped_pipeline_runs_with_scripted(name: str) -> None:
    pipeline = load_pipeline(name, default_model="scripted")
    scripted = ScriptedProvider(
        {"look": ["The cyan block is on the table."], "look_plus": ["The gripper is empty."],
         "explain": ["Pick it again, then place it."],
         "replan": [f"New plan: {GOOD_PLAN}"], "replan_with_image": [GOOD_PLAN]},
        cycle=True,  # a voting stage asks for several answers
    )
    result = run_pipeline(pipeline, inputs(), Router(providers={"scripted": scripted}))
    assert result.ok and result.plan == EXPECTED, result.failure
    assert len(scripted.requests) == sum(s.samples for s in pipeline.stages)


def test_reference_answers_are_cached_with_hints_in_the_key(tmp_path: Path) -> None:
    pipeline = load_pipeline("lera", default_model="reference")
    router = Router(RouterSettings(), ResponseCache(tmp_path, "record"))
    run_pipeline(pipeline, inputs(hints=HINTS), router)
    replay = Router(RouterSettings(), ResponseCache(tmp_path, "replay"))
    assert run_pipeline(pipeline, inputs(hints=HINTS), replay).plan == EXPECTED
    other = HINTS.model_copy(update={"failure": "the block was knocked over"})
    with pytest.raises(CacheMiss):
        run_pipeline(pipeline, inputs(hints=other), replay)


def test_missing_model_is_a_config_error() -> None:
    from lera_flow.errors import PipelineError

    with pytest.raises(PipelineError, match="no model"):
        run_pipeline(load_pipeline("ra"), inputs(), Router())


def test_an_oversized_answer_is_cut_before_it_is_passed_on_re_asked_or_stored() -> None:
    """A runaway 4 MB answer in every stage: each request stays small, the record notes the length."""
    huge = "The scene. " + "blah " * 800_000
    with FakeOpenAIServer(FakeReply.of(huge)) as server:
        result = run_pipeline(load_pipeline("lera", default_model="openai/fake-vlm"), inputs(),
                              fake_router(server, None))
        sizes = [len(r.raw) for r in server.chat_requests]
    assert result.failure is not None and result.failure.kind == "invalid_plan"
    caps = {s.id: s.max_output_chars for s in load_pipeline("lera").stages}
    for stage in result.stages:
        assert len(stage.raw_output) == caps[stage.stage]
        assert stage.raw_output_chars == len(huge)
    assert len(sizes) == 2 + 1 + 2  # look, explain, replan + 2 re-asks
    assert max(sizes) < 8 * max(caps.values())  # requests carry excerpts, never the 4 MB
    assert len(result.model_dump_json()) < 20 * max(caps.values())


def test_the_output_cap_is_configurable_per_stage() -> None:
    pipeline = load_pipeline("lera", overrides=["stages.explain.max_output_chars=500"])
    caps = {s.id: s.max_output_chars for s in pipeline.stages}
    assert caps["explain"] == 500 and caps["look"] > 500


# -- the strict reading (the official runner's) ---------------------------------------

FENCED = f"Here is the corrected plan:\n```python\n[{GOOD_PLAN}]\n```"


@pytest.mark.parametrize("override", ["stages.replan.parse=strict", "parse=strict"])
def test_the_strict_reading_refuses_what_the_official_runner_refuses_and_never_re_asks(override: str) -> None:
    pipeline = load_pipeline("ra", default_model="scripted", overrides=[override])
    replan = next(s for s in pipeline.stages if s.id == "replan")
    assert (replan.parse, replan.reasks) == ("strict", 0)
    scripted = ScriptedProvider([FENCED], cycle=True)
    result = run_pipeline(pipeline, inputs(), Router(providers={"scripted": scripted}))
    assert result.failure is not None and result.failure.kind == "invalid_plan"
    assert "is not one of the available actions" in result.failure.message
    assert result.stages[-1].attempts == 1 and len(scripted.requests) == 1
    official = ScriptedProvider([f"[{GOOD_PLAN.replace('place(', 'place_on_top_of(')}]"])
    assert run_pipeline(pipeline, inputs(), Router(providers={"scripted": official})).plan == EXPECTED


def test_the_tolerant_reading_stays_the_default() -> None:
    pipeline = load_pipeline("ra", default_model="scripted")
    assert {s.parse for s in pipeline.stages} == {"tolerant"}
    result = run_pipeline(pipeline, inputs(), Router(providers={"scripted": ScriptedProvider([FENCED])}))
    assert result.plan == EXPECTED
