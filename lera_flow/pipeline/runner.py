"""Run a loaded pipeline once: stage by stage through the router, to a new plan.

``run_pipeline`` gathers each stage's variables (``input.*`` from the
``ReplanInputs`` and the action schema, ``<stage>.output`` from earlier
stages), renders the stage, asks the router, parses ``plan`` outputs with the
action schema and re-asks with the parse error. It never knows what a stage
does. Invalid plans and provider failures come back as a ``ReplanResult``
failure; ``CacheMiss`` and config errors propagate.
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass
from typing import Any, Sequence

from lera_flow.cache.keys import messages_digest
from lera_flow.errors import BudgetExceeded, PipelineError, PlanError, ProviderError
from lera_flow.messages import ChatMessage, ImagePart
from lera_flow.pipeline.result import ReplanFailure, ReplanInputs, ReplanResult, StageRecord
from lera_flow.pipeline.spec import Pipeline, ResolvedStage
from lera_flow.pipeline.wiring import agent_values, stage_variables
from lera_flow.router.reference import is_reference
from lera_flow.router.request import Completion, CompletionRequest
from lera_flow.schemas.plan import Plan


@dataclass(frozen=True)
class _Prepared:
    """Everything about a pipeline that does not change between runs."""

    schema: Any
    schema_hash: str
    schema_texts: dict[str, str]
    template_hashes: dict[str, str]
    models: dict[str, str | None]


_PREPARED: dict[tuple[Any, ...], tuple[weakref.ref[Pipeline], _Prepared]] = {}
_PREPARED_LOCK = threading.Lock()


def _prepare(pipeline: Pipeline, action_schema: str | None, search_path: Sequence[str]) -> _Prepared:
    """The pipeline's schema, schema texts and template hashes (computed once per pipeline)."""
    cache_key = (id(pipeline), action_schema, tuple(str(p) for p in search_path))
    with _PREPARED_LOCK:
        entry = _PREPARED.get(cache_key)
        if entry is not None and entry[0]() is pipeline:
            return entry[1]
    from lera_flow.schemas.action_schema import load_action_schema
    from lera_flow.stages.render import template_hash

    schema = load_action_schema(action_schema or pipeline.spec.action_schema, search_path=tuple(search_path))
    prepared = _Prepared(
        schema=schema,
        schema_hash=schema.content_hash(),
        schema_texts=schema.prompt_texts(),
        template_hashes={stage.id: template_hash(stage.spec) for stage in pipeline.stages},
        models={stage.id: stage.node.model for stage in pipeline.stages},
    )
    with _PREPARED_LOCK:
        for key in [k for k, (ref, _) in _PREPARED.items() if ref() is None]:
            del _PREPARED[key]
        _PREPARED[cache_key] = (weakref.ref(pipeline), prepared)
    return prepared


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


def _hint_plan(inputs: ReplanInputs, prepared: _Prepared) -> Plan | None:
    """The reference hints' plan as a ``Plan`` of the run's schema (None without hints)."""
    if inputs.hints is None:
        return None
    from lera_flow.schemas.parser import parse_plan

    try:
        return parse_plan("\n".join(inputs.hints.plan), prepared.schema, inputs.objects)
    except PlanError as exc:
        raise PlanError(f"the reference hints' plan does not parse: {exc.reason}", step=exc.step) from exc


class _StageCall:
    """Accumulates one stage's attempts into a ``StageRecord``."""

    def __init__(self, stage: ResolvedStage, model: str, messages: tuple[ChatMessage, ...]) -> None:
        self.stage = stage
        self.model = model
        self.first_messages = messages
        self.completions: list[Completion] = []
        self.parse_errors: list[str] = []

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
            raw_output=done[-1].text if done else "",
            attempts=len(done),
            parse_errors=tuple(self.parse_errors),
            latency_s=sum(c.latency_s for c in done),
            prompt_tokens=None if not done or None in prompt else sum(prompt),  # type: ignore[arg-type]
            completion_tokens=None if not done or None in completion else sum(completion),  # type: ignore[arg-type]
            cost_usd=None if not done or None in costs else sum(costs),  # type: ignore[arg-type]
            cache_hit=bool(done) and all(c.cache_hit for c in done),
        )


def run_pipeline(
    pipeline: Pipeline,
    inputs: ReplanInputs,
    router: Any,
    *,
    model: str | None = None,
    action_schema: str | None = None,
    search_path: Sequence[str] = (),
    raise_errors: bool = False,
) -> ReplanResult:
    """Run every stage of ``pipeline`` on ``inputs`` and return the new plan (or why not).

    ``model`` is used for stages whose node names none (default: the router's
    ``settings.model``); ``action_schema`` overrides the pipeline's.
    ``raise_errors=True`` raises the ``PlanError``/``ProviderError`` instead of
    returning a result with a ``failure`` (for callers that want exceptions).
    """
    from lera_flow.schemas.parser import parse_plan
    from lera_flow.stages.render import render_stage

    prepared = _prepare(pipeline, action_schema, search_path)
    default_model = model or getattr(getattr(router, "settings", None), "model", None)
    from lera_flow.schemas.calls import render_calls

    calls = render_calls(prepared.schema, inputs.objects) if prepared.schema.list_calls else None
    agent = agent_values(inputs, **prepared.schema_texts, action_calls=calls)
    outputs: dict[str, Any] = {}
    records: list[StageRecord] = []
    hint_plan: Plan | None = None
    hint_plan_done = False

    for stage in pipeline.stages:
        stage_model = prepared.models[stage.id] or default_model
        if not stage_model:
            raise PipelineError(f"stage {stage.id!r} has no model and the run gives none (--model)")
        hints = None
        if is_reference(stage_model):
            hints = inputs.hints
            if not hint_plan_done:
                hint_plan, hint_plan_done = _hint_plan(inputs, prepared), True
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
                template_hash=prepared.template_hashes[stage.id],
                schema_hash=prepared.schema_hash,
                hints=hints,
                hint_plan=hint_plan if hints is not None else None,
            )
            try:
                completion = router.complete(request)
            except ProviderError as exc:
                if raise_errors:
                    raise
                records.append(call.record())
                kind = "budget_exceeded" if isinstance(exc, BudgetExceeded) else "provider_error"
                return _failed(pipeline, records, kind, exc)
            call.completions.append(completion)
            if stage.spec.output != "plan":
                outputs[stage.id] = completion.text
                break
            try:
                outputs[stage.id] = parse_plan(completion.text, prepared.schema, inputs.objects)
                break
            except PlanError as exc:
                call.parse_errors.append(str(exc))
                if len(call.parse_errors) > stage.reasks:
                    if raise_errors:
                        raise
                    records.append(call.record())
                    return _failed(pipeline, records, "invalid_plan", exc)
                messages = messages + _reask_messages(stage, exc, completion.text)
        records.append(call.record())

    plan = outputs.get(pipeline.output_stage)
    if not isinstance(plan, Plan):
        raise PipelineError(f"the output stage {pipeline.output_stage!r} did not produce a plan")
    return ReplanResult(pipeline=pipeline.name, plan=plan, stages=tuple(records))


def _failed(pipeline: Pipeline, records: list[StageRecord], kind: Any, exc: Exception) -> ReplanResult:
    return ReplanResult(
        pipeline=pipeline.name,
        failure=ReplanFailure(kind=kind, message=str(exc)),
        stages=tuple(records),
    )
