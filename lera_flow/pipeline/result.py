"""What goes into a pipeline run and what comes out of it.

``ReplanInputs`` is what the agent (or a robot integrator) hands the runner
when an action failed; ``ReplanResult`` is the new plan plus a record of every
stage call. Both are plain pydantic values, JSON-serialisable for episode
records. Executing a pipeline is ``lera_flow.pipeline.runner``.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_serializer

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.messages import Image, PrivilegedContext


class ReplanInputs(BaseModel):
    """The agent's side of a replan request (``input.*`` in pipeline YAML)."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)

    instruction: str
    image: Image | None = None
    images: tuple[Image, ...] = ()
    """The last frames, oldest first (the current one last), as the pipeline's ``frames`` asks."""
    observation: str = ""
    executed_actions: Plan = Plan()
    """Every action executed so far in the episode (reported successful)."""
    executed_in_plan: Plan | None = None
    """The actions of the current plan executed before the failure (after a replan, only the
    new plan's); None: the same as ``executed_actions``."""
    failed_action: Action | None = None
    remaining_plan: Plan = Plan()
    """The plan from the failed action on (the failed action first)."""
    plan: Plan = Plan()
    """The whole current plan (executed + remaining)."""
    objects: tuple[str, ...] | dict[str, str | tuple[str, ...]] = ()
    """Object vocabulary for the plan parser: canonical names, or surface name ->
    canonical name(s) (several candidates make a surface name ambiguous)."""
    privileged: PrivilegedContext | None = Field(None, exclude=True)
    """The environment's privileged truth, opaque (see ``PrivilegedContext``); never
    rendered, never stored, read only by the ``reference`` provider."""


FailureKind = Literal["invalid_plan", "provider_error", "budget_exceeded", "refusal", "blocked", "empty"]
"""Why a replan has no plan. ``refusal``: the model declined (in words, or as its provider
reports it); ``blocked``: the provider's safety filter stopped the prompt or the answer;
``empty``: the answer held nothing. These three end the replan the same way at any stage."""


class SampleRecord(BaseModel):
    """One of a voting stage's answers: its text, how it parsed, whether it is valid."""

    model_config = ConfigDict(frozen=True)

    draw: int
    """0-based: the order in which the samples were asked for (ties go to the lower)."""
    raw_output: str = ""
    raw_output_chars: int | None = None
    attempts: int = 1
    parse_errors: tuple[str, ...] = ()
    outcomes: tuple[str, ...] = ()
    """Its answers that were not answers (``refusal: ...``, ``blocked``, ``empty``)."""
    plan: Plan | None = None
    """The parsed plan (None: it did not parse, after its re-asks)."""
    violations: tuple[str, ...] = ()
    """What the action schema's validator refuses in ``plan``, from the believed state."""
    latency_s: float = 0.0
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    cost_usd: float | None = None
    cache_hit: bool = False

    @property
    def valid(self) -> bool:
        return self.plan is not None and not self.violations


class VoteRecord(BaseModel):
    """How a voting stage chose its plan among its samples."""

    model_config = ConfigDict(frozen=True)

    rule: str
    """``majority``, ``first_valid`` or ``majority_valid``."""
    chosen: int | None = None
    """The draw whose plan goes on (None: no sample parsed)."""
    agreeing: int = 0
    """Samples whose plan equals the chosen one (the chosen one included)."""
    parsed: int = 0
    valid: int = 0
    fallback: bool = False
    """No sample was valid: a ``*_valid`` rule chose among every parsed plan instead."""
    overruled_first: bool = False
    """The chosen plan is not the first draw's answer (another plan, or the first did not parse)."""


class StageRecord(BaseModel):
    """One stage's call(s): what was sent (by hash), what came back, what it cost."""

    model_config = ConfigDict(frozen=True)

    stage: str
    uses: str
    model: str
    messages_sha256: str
    """Hash of the rendered messages (images by hash) of the first attempt."""
    prompt_text: str = ""
    """The rendered text of the first attempt (images replaced by a placeholder)."""
    raw_output: str = ""
    """The model's text of the last attempt, cut to the stage's ``max_output_chars``."""
    raw_output_chars: int | None = None
    """The full length of that text when it was cut (None: stored whole)."""
    attempts: int = 1
    """Answers taken: 1 + re-asks (0 when the stage's call failed)."""
    provider_attempts: int = 0
    """Attempts made to the provider (each HTTP try), failed ones (429, 5xx, timeouts)
    included; 0 for a cache hit."""
    parse_errors: tuple[str, ...] = ()
    outcomes: tuple[str, ...] = ()
    """Each attempt's answer that was not an answer, as ``kind: reason`` (re-asked or final)."""
    latency_s: float = 0.0
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    cost_usd: float | None = None
    """None means unknown (not free)."""
    cache_hit: bool = False
    cache_hits: int | None = None
    """Calls answered from the cache (None in records written before it was counted)."""
    shared_hits: int = 0
    """Of those, answers recorded for another episode (the shared ``prompt`` scope)."""
    notes: tuple[str, ...] = ()
    """What the router changed in an answer (e.g. a negative token count dropped)."""
    samples: tuple[SampleRecord, ...] = ()
    """Every answer of a stage that drew several (``samples: N``); the totals above
    (attempts, tokens, cost, cache hits) add them all up."""
    vote: VoteRecord | None = None

    @model_serializer(mode="wrap")
    def _without_an_unused_vote(self, handler: Any) -> Any:
        """A stage that did not vote is written as before votes existed (records stay small
        and recordings comparable); reading fills the defaults back in."""
        data = handler(self)
        if isinstance(data, dict) and self.vote is None and not self.samples:
            data.pop("samples", None)
            data.pop("vote", None)
        return data


class ReplanFailure(BaseModel):
    model_config = ConfigDict(frozen=True)

    kind: FailureKind
    message: str
    error: str = ""
    """The exception's class name (``AuthenticationError``, ``PlanError``, ...)."""
    stage: str = ""
    """The stage whose call or answer failed."""
    model: str = ""


class ReplanResult(BaseModel):
    """A new plan (or why there is none) and the record of how it was made."""

    model_config = ConfigDict(frozen=True)

    pipeline: str
    plan: Plan | None = None
    failure: ReplanFailure | None = None
    stages: tuple[StageRecord, ...] = ()

    @property
    def ok(self) -> bool:
        return self.plan is not None
