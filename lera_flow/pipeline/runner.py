"""Run a loaded pipeline once: stage by stage through the router, to a new plan.

``run_pipeline`` gathers each stage's variables (``input.*`` from the
``ReplanInputs`` and the action schema, ``<stage>.output`` from earlier
stages), renders the stage, asks the router, parses ``plan`` outputs with the
action schema (tolerantly, or strictly as the official runner does) and re-asks
with the parse error. An answer that is a refusal, a block or empty ends the run
at whichever stage meets it (``lera_flow.pipeline.answers``; a stage may re-ask
instead). It never knows what a stage does. Invalid plans, such answers and
provider failures come back as a ``ReplanResult`` failure; ``CacheMiss`` and
config errors propagate.
"""

from __future__ import annotations

from typing import Any, Sequence

from lera_flow.cache.keys import EpisodeCalls, messages_digest
from lera_flow.errors import BudgetExceeded, NoAnswer, PipelineError, PlanError, ProviderError
from lera_flow.messages import ChatMessage, ImagePart
from lera_flow.pipeline.result import ReplanFailure, ReplanInputs, ReplanResult, StageRecord
from lera_flow.pipeline.spec import Pipeline, ResolvedStage
from lera_flow.pipeline.wiring import agent_values, stage_variables
from lera_flow.router.request import Completion, CompletionRequest
from lera_flow.schemas.plan import Plan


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

    def __init__(self, stage: ResolvedStage, model: str, messages: tuple[ChatMessage, ...]) -> None:
        self.stage = stage
        self.model = model
        self.first_messages = messages
        self.completions: list[Completion] = []
        self.parse_errors: list[str] = []
        self.outcomes: list[str] = []
        self.last_text = ""
        self.last_full_chars: int | None = None
        self.failed_attempts = 0
        """HTTP attempts of a call that ended in a provider error."""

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
    """
    from lera_flow.pipeline.answers import answer_outcome
    from lera_flow.schemas.parser import read_plan
    from lera_flow.stages.render import render_stage

    from lera_flow.schemas.calls import render_calls

    schema = pipeline.action_schema
    calls = render_calls(schema, inputs.objects) if schema.list_calls else None
    agent = agent_values(inputs, **pipeline.schema_texts, action_calls=calls)
    outputs: dict[str, Any] = {}
    records: list[StageRecord] = []

    for stage in pipeline.stages:
        stage_model = stage.model
        if not stage_model:
            raise PipelineError(f"stage {stage.id!r} has no model and the run gives none (--model)")
        messages = render_stage(
            stage.spec, stage_variables(stage, agent, outputs), stage_id=stage.id
        )
        call = _StageCall(stage, stage_model, messages)
        while True:
            request = CompletionRequest(
                stage=stage.id,
                stage_spec=stage.spec.name,
                output=stage.spec.output,
                model=stage_model,
                messages=messages,
                decoding=stage.decoding,
                template_hash=stage.template_hash,
                schema_hash=pipeline.schema_hash,
                privileged=inputs.privileged,
                sample=episode.next(stage.id) if episode is not None else None,
            )
            try:
                completion = router.complete(request)
            except ProviderError as exc:
                if raise_errors:
                    raise
                call.failed_attempts = int(getattr(exc, "attempts", 0))
                records.append(call.record())
                kind = "budget_exceeded" if isinstance(exc, BudgetExceeded) else "provider_error"
                return _failed(pipeline, records, kind, exc, stage.id, stage_model)
            text = call.answer(completion)
            outcome, detail = answer_outcome(completion)
            if outcome != "answer":
                call.outcomes.append(f"{outcome}: {detail}" if detail else outcome)
                if outcome in stage.reask_on and len(call.outcomes) <= stage.outcome_reasks:
                    continue  # the same prompt again, as the stage asks
                error = NoAnswer(outcome, detail=detail, stage=stage.id, model=stage_model)
                if raise_errors:
                    raise error
                records.append(call.record())
                return _failed(pipeline, records, outcome, error, stage.id, stage_model)
            if stage.spec.output != "plan":
                outputs[stage.id] = text
                break
            try:
                outputs[stage.id] = read_plan(text, pipeline.action_schema, inputs.objects, stage.parse)
                break
            except PlanError as exc:
                call.parse_errors.append(str(exc))
                if len(call.parse_errors) > stage.reasks:
                    if raise_errors:
                        raise
                    records.append(call.record())
                    return _failed(pipeline, records, "invalid_plan", exc, stage.id, stage_model)
                messages = messages + _reask_messages(stage, exc, text)
        records.append(call.record())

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
