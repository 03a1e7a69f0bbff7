"""Run a loaded pipeline once: stage by stage through the router, to a new plan.

``run_pipeline`` gathers each stage's variables (``input.*`` from the
``ReplanInputs`` and the action schema, ``<stage>.output`` from earlier
stages), renders the stage, asks the router, parses ``plan`` outputs with the
action schema (tolerantly, or strictly as the official runner does) and re-asks
with the parse error. An answer that is a refusal, a block or empty ends the run
at whichever stage meets it (``lera_flow.pipeline.answers``; a stage may re-ask
instead). A stage with ``samples: N`` draws N answers (each its own call) and a
vote (``lera_flow.pipeline.voting``) picks the plan; stages that do not read
each other run side by side (``lera_flow.pipeline.schedule``). It never knows
what a stage does. Invalid plans, such answers and provider failures come back
as a ``ReplanResult`` failure; ``CacheMiss`` and config errors propagate.
"""

from __future__ import annotations

from typing import Any, Sequence

from lera_flow.cache.keys import EpisodeCalls, SampleIdentity, messages_digest
from lera_flow.errors import BudgetExceeded, NoAnswer, PipelineError, PlanError, ProviderError
from lera_flow.messages import ChatMessage, ImagePart
from lera_flow.pipeline.result import (
    ReplanFailure, ReplanInputs, ReplanResult, SampleRecord, StageRecord, VoteRecord,
)
from lera_flow.action_schemas.plan import Plan
from lera_flow.pipeline.pipeline_spec import Pipeline, ResolvedStage
from lera_flow.pipeline.schedule import Raised, run_all, run_graph
from lera_flow.pipeline.voting import believed_prefix, choose, violations_after
from lera_flow.pipeline.wiring import agent_values, parse_ref, stage_variables
from lera_flow.router.request import Completion, CompletionRequest


def prompt_text(messages: Sequence[ChatMessage]) -> str:
    """The rendered messages as readable text, each image as a placeholder with its hash."""
    blocks = []
    for message in messages:
        text = "".join(
            f"[image {p.image.label} sha256:{p.image.sha256[:12]}]" if isinstance(p, ImagePart) else p.text
            for p in message.content
        )
        blocks.append(f"[{message.role}]\n{text}")
    return "\n\n".join(blocks)


def _reask_messages(stage: ResolvedStage, error: PlanError, previous: str) -> tuple[ChatMessage, ...]:
    from lera_flow.stages.render import render_reask

    follow_up = render_reask(stage.spec, str(error), previous)
    return (ChatMessage.of_text("assistant", previous), follow_up)


class _StageCall:
    """Accumulates one stage's attempts into a ``StageRecord``."""

    def __init__(self, stage: ResolvedStage, model: str, messages: tuple[ChatMessage, ...], draw: int = 0,
                 episode: EpisodeCalls | None = None) -> None:
        self.stage = stage
        self.draw = draw
        self.episode = episode
        self.model = model
        self.first_messages = messages
        self.completions: list[Completion] = []
        self.parse_errors: list[str] = []
        self.outcomes: list[str] = []
        self.last_text = ""
        self.last_full_chars: int | None = None
        self.failed_attempts = 0
        """HTTP attempts of a call that ended in a provider error."""

    def next_sample(self) -> SampleIdentity | None:
        """This attempt's sample identity. The draws of a voting stage count their calls
        apart (one counter per draw, in the draw's own thread), so the ordinals do not
        depend on which draw's call came first; the draw index tells them apart."""
        if self.episode is None:
            return None
        if self.stage.vote is None:
            return self.episode.next(self.stage.id)
        counted = self.episode.next(f"{self.stage.id}#draw{self.draw}")
        return counted.model_copy(update={"stage": self.stage.id})

    def answer(self, completion: Completion) -> str:
        """Take one answer; the text to use, cut to the stage's cap."""
        self.completions.append(completion)
        cap = self.stage.max_output_chars
        text = completion.text
        self.last_full_chars = len(text) if len(text) > cap else None
        self.last_text = text[:cap]
        return self.last_text

    def record(self) -> StageRecord:
        done = self.completions
        prompt = [c.prompt_tokens for c in done]
        completion = [c.completion_tokens for c in done]
        costs = [c.cost_usd for c in done]
        return StageRecord(
            stage=self.stage.id,
            uses=self.stage.spec.name,
            model=self.model,
            messages_sha256=messages_digest(self.first_messages),
            prompt_text=prompt_text(self.first_messages),
            raw_output=self.last_text,
            raw_output_chars=self.last_full_chars,
            attempts=len(done),
            provider_attempts=sum(c.attempts for c in done) + self.failed_attempts,
            parse_errors=tuple(self.parse_errors),
            outcomes=tuple(self.outcomes),
            latency_s=sum(c.latency_s for c in done),
            prompt_tokens=None if not done or None in prompt else sum(prompt),  # type: ignore[arg-type]
            completion_tokens=None if not done or None in completion else sum(completion),  # type: ignore[arg-type]
            cost_usd=None if not done or None in costs else sum(costs),  # type: ignore[arg-type]
            cache_hit=bool(done) and all(c.cache_hit for c in done),
            cache_hits=sum(c.cache_hit for c in done),
            shared_hits=sum(c.shared_hit for c in done),
            notes=tuple(note for c in done for note in c.notes),
        )

    def sample_record(self, plan: Plan | None, violations: tuple[str, ...]) -> SampleRecord:
        whole = self.record()
        return SampleRecord(
            draw=self.draw, plan=plan, violations=violations,
            **whole.model_dump(include={"raw_output", "raw_output_chars", "attempts", "parse_errors", "outcomes",
                                        "latency_s",
                                        "prompt_tokens", "completion_tokens", "cost_usd", "cache_hit"}),
        )


class _Outcome:
    """One stage's end: its record, and its output or the error that stopped it."""

    def __init__(self, record: StageRecord, value: Any = None, error: Exception | None = None) -> None:
        self.record = record
        self.value = value
        self.error = error


def _width(router: Any, model: str) -> int:
    fan_out = getattr(router, "fan_out", None)
    return int(fan_out(model)) if fan_out is not None else 1


def _attempts(
    call: _StageCall, pipeline: Pipeline, inputs: ReplanInputs, router: Any
) -> tuple[Any, Exception | None]:
    """Ask for one answer and re-ask on parse errors (or on the outcomes the stage re-asks
    on): (text or plan, None) or (None, the ``ProviderError``, ``NoAnswer`` or ``PlanError``
    that ended it)."""
    from lera_flow.action_schemas.parser import read_plan
    from lera_flow.pipeline.answers import answer_outcome

    stage, messages = call.stage, call.first_messages
    decoding = stage.decoding
    if call.draw and decoding.seed is not None:  # a seeded provider would repeat the first answer
        decoding = decoding.model_copy(update={"seed": decoding.seed + call.draw})
    while True:
        request = CompletionRequest(
            stage=stage.id,
            stage_spec=stage.spec.name,
            output=stage.spec.output,
            model=call.model,
            messages=messages,
            decoding=decoding,
            template_hash=stage.template_hash,
            schema_hash=pipeline.schema_hash,
            draw=call.draw,
            privileged=inputs.privileged,
            sample=call.next_sample(),
        )
        try:
            completion = router.complete(request)
        except ProviderError as exc:
            call.failed_attempts = int(getattr(exc, "attempts", 0))
            return None, exc
        text = call.answer(completion)
        outcome, detail = answer_outcome(completion)
        if outcome != "answer":
            call.outcomes.append(f"{outcome}: {detail}" if detail else outcome)
            if outcome in stage.reask_on and len(call.outcomes) <= stage.outcome_reasks:
                continue  # the same prompt again, as the stage asks
            return None, NoAnswer(outcome, detail=detail, stage=stage.id, model=call.model)
        if stage.spec.output != "plan":
            return text, None
        try:
            return read_plan(text, pipeline.action_schema, inputs.objects, stage.parse), None
        except PlanError as exc:
            call.parse_errors.append(str(exc))
            if len(call.parse_errors) > stage.reasks:
                return None, exc
            messages = messages + _reask_messages(stage, exc, text)


def _run_stage(
    stage: ResolvedStage, pipeline: Pipeline, inputs: ReplanInputs, router: Any,
    agent: dict[str, Any], outputs: dict[str, Any], episode: EpisodeCalls | None = None,
) -> _Outcome:
    from lera_flow.stages.render import render_stage

    stage_model = stage.model
    if not stage_model:
        raise PipelineError(f"stage {stage.id!r} has no model and the run gives none (--model)")
    messages = render_stage(stage.spec, stage_variables(stage, agent, outputs), stage_id=stage.id)
    if stage.vote is None:
        call = _StageCall(stage, stage_model, messages, episode=episode)
        value, error = _attempts(call, pipeline, inputs, router)
        return _Outcome(call.record(), value, error)
    calls = [_StageCall(stage, stage_model, messages, draw=i, episode=episode) for i in range(stage.samples)]
    answers = run_all([lambda c=c: _attempts(c, pipeline, inputs, router) for c in calls],  # type: ignore[misc]
                      _width(router, stage_model))
    return _voted(stage, calls, answers, pipeline, inputs)


def _voted(
    stage: ResolvedStage, calls: list[_StageCall], answers: list[tuple[Any, Exception | None]],
    pipeline: Pipeline, inputs: ReplanInputs,
) -> _Outcome:
    """The stage's record with every sample and the vote; a provider failure of any
    sample fails the stage (the first one, in draw order)."""
    prefix = believed_prefix(inputs.executed_actions, inputs.failed_action)
    plans = [value if error is None else None for value, error in answers]
    checked = [violations_after(p, prefix, pipeline.action_schema) if p is not None else () for p in plans]
    samples = tuple(c.sample_record(p, v) for c, p, v in zip(calls, plans, checked))
    chosen, fallback = choose(stage.vote, plans, [p is not None and not v for p, v in zip(plans, checked)])  # type: ignore[arg-type]
    plan = plans[chosen] if chosen is not None else None
    vote = VoteRecord(
        rule=stage.vote or "majority", chosen=chosen,
        agreeing=sum(p == plan for p in plans) if plan is not None else 0,
        parsed=sum(p is not None for p in plans), valid=sum(s.valid for s in samples),
        fallback=fallback, overruled_first=chosen is not None and plans[0] != plan,
    )
    record = _combined(calls, samples, vote)
    provider_error = next((e for _, e in answers if isinstance(e, ProviderError)), None)
    if provider_error is not None:
        return _Outcome(record, None, provider_error)
    if plan is None:  # the replan ends as the first draw alone would have ended it
        first = answers[0][1]
        if isinstance(first, PlanError):
            first = PlanError(f"none of the {len(calls)} samples gave a plan; the first: {first.reason}",
                              step=first.step, text=first.text)
        return _Outcome(record, None, first)
    return _Outcome(record, plan)


def _combined(calls: list[_StageCall], samples: tuple[SampleRecord, ...], vote: VoteRecord) -> StageRecord:
    """One record for the stage: the chosen sample's text, every sample's cost added up."""
    shown = samples[vote.chosen] if vote.chosen is not None else samples[0]

    def total(field: str) -> Any:  # over the samples that made a call (a refused one made none)
        values = [getattr(s, field) for s in samples if s.attempts]
        return None if not values or None in values else sum(values)

    return calls[0].record().model_copy(update={
        "raw_output": shown.raw_output,
        "raw_output_chars": shown.raw_output_chars,
        "attempts": sum(s.attempts for s in samples),
        "parse_errors": tuple(f"sample {s.draw + 1}: {e}" for s in samples for e in s.parse_errors),
        "outcomes": tuple(f"sample {s.draw + 1}: {o}" for s in samples for o in s.outcomes),
        "latency_s": max(s.latency_s for s in samples),
        "prompt_tokens": total("prompt_tokens"),
        "completion_tokens": total("completion_tokens"),
        "cost_usd": total("cost_usd"),
        "cache_hit": all(s.cache_hit for s in samples),
        "cache_hits": sum(c.record().cache_hits or 0 for c in calls),
        "provider_attempts": sum(c.record().provider_attempts for c in calls),
        "shared_hits": sum(c.record().shared_hits for c in calls),
        "notes": tuple(note for c in calls for note in c.record().notes),
        "samples": samples,
        "vote": vote,
    })


def _reads(stage: ResolvedStage) -> list[str]:
    refs = (parse_ref(wire) for wire in stage.node.inputs.values())
    return [ref.name for ref in refs if ref is not None and ref.source == "stage"]


def run_pipeline(
    pipeline: Pipeline,
    inputs: ReplanInputs,
    router: Any,
    *,
    raise_errors: bool = False,
    episode: EpisodeCalls | None = None,
) -> ReplanResult:
    """Run every stage of ``pipeline`` on ``inputs`` and return the new plan (or why not).

    The pipeline is already resolved (``load_pipeline``): each stage's model,
    template and hash, and the action schema, are fixed. ``raise_errors=True``
    raises the ``PlanError``/``ProviderError`` instead of returning a result with
    a ``failure`` (for callers that want exceptions). ``episode`` counts the episode's
    calls per stage, so each request names its sample (the cache key's sample identity).
    Stages that do not read each other run at once (as many as the router lets calls
    of their models run); the result is the one the stages would give run one by one
    in pipeline order.
    """
    from lera_flow.action_schemas.calls import render_calls

    schema = pipeline.action_schema
    calls = render_calls(schema, inputs.objects) if schema.list_calls else None
    agent = agent_values(inputs, **pipeline.schema_texts, action_calls=calls)
    outputs: dict[str, Any] = {}
    by_id = {stage.id: stage for stage in pipeline.stages}
    reads = {stage.id: _reads(stage) for stage in pipeline.stages}
    order = [s.id for s in pipeline.stages]
    # two stages may run at once unless each stage reads the one just before it
    branches = any(before not in reads[after] for before, after in zip(order, order[1:]))
    width = max((_width(router, s.model) for s in pipeline.stages if s.model), default=1) if branches else 1

    def run(stage_id: str) -> _Outcome:
        outcome = _run_stage(by_id[stage_id], pipeline, inputs, router, agent, outputs, episode)
        if outcome.error is None:
            outputs[stage_id] = outcome.value
        return outcome

    ran = run_graph(order, reads, run, lambda o: o.error is not None, width)
    records = [o.record for _, o in ran if not isinstance(o, Raised)]
    last_id, last = ran[-1]
    if isinstance(last, Raised):
        raise last.error
    if last.error is not None:
        if raise_errors:
            raise last.error
        error = last.error
        kind = (error.outcome if isinstance(error, NoAnswer)
                else "budget_exceeded" if isinstance(error, BudgetExceeded)
                else "provider_error" if isinstance(error, ProviderError) else "invalid_plan")
        return _failed(pipeline, records, kind, error, last_id, by_id[last_id].model or "")

    plan = outputs.get(pipeline.output_stage)
    if not isinstance(plan, Plan):
        raise PipelineError(f"the output stage {pipeline.output_stage!r} did not produce a plan")
    return ReplanResult(pipeline=pipeline.name, plan=plan, stages=tuple(records))


def _failed(
    pipeline: Pipeline, records: list[StageRecord], kind: Any, exc: Exception, stage: str, model: str
) -> ReplanResult:
    return ReplanResult(
        pipeline=pipeline.name,
        failure=ReplanFailure(kind=kind, message=str(exc), error=type(exc).__name__, stage=stage, model=model),
        stages=tuple(records),
    )
