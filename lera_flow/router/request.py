"""The values that cross the router seam: a completion request and its answer.

``CompletionRequest`` is what the pipeline runner hands the router for one
model call; ``Completion`` is what comes back (from a provider or the cache).
``ProviderReply`` is what a provider adapter returns before the router adds
latency, cache and accounting information.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.cache.keys import SampleIdentity
from lera_flow.messages import ChatMessage, Decoding, PrivilegedContext
from lera_flow.stages.stage_spec import OutputKind


Outcome = Literal["answer", "refusal", "blocked", "empty"]
"""What an answer is: text to use, the model's refusal, the provider's block, or nothing."""


class CompletionRequest(BaseModel):
    """One model call of one pipeline stage."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)

    stage: str
    """Stage id in the pipeline (named in errors, e.g. a replay ``CacheMiss``)."""
    stage_spec: str
    """Name of the stage spec (``look``, ``explain``, ``replan``)."""
    output: OutputKind
    model: str
    """litellm model string, or ``reference`` / ``scripted/...``."""
    messages: tuple[ChatMessage, ...]
    decoding: Decoding = Decoding()
    template_hash: str = ""
    schema_hash: str = ""
    draw: int = Field(0, ge=0)
    """Which of a stage's samples this call is (0: the first or only answer). Samples
    are distinct calls: a draw other than 0 is part of the cache key."""
    privileged: PrivilegedContext | None = Field(None, exclude=True)
    """The environment's privileged truth, opaque: the router hands it only to a
    provider marked ``privileged`` and strips it for every other one."""
    sample: SampleIdentity | None = None
    """Which sample this call is (episode and the stage's call ordinal); part of the cache key
    in the default ``episode`` scope. None outside a run."""


class ProviderReply(BaseModel):
    """A provider's answer, before the router adds timing and cache facts."""

    model_config = ConfigDict(frozen=True)

    text: str
    model_id: str = ""
    """The model the provider says answered (may differ from the requested string)."""
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    cost_usd: float | None = None
    """None means unknown (not free)."""
    outcome: Outcome = "answer"
    """What the provider said the answer is (``lera_flow.router.outcomes``)."""
    outcome_detail: str = ""
    """The provider's reason for an outcome other than ``answer`` (``stop_reason: refusal``)."""


class Completion(BaseModel):
    """The router's answer to a ``CompletionRequest``."""

    model_config = ConfigDict(frozen=True)

    text: str
    provider: str
    model: str
    model_id: str = ""
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    cost_usd: float | None = None
    """None means unknown (not free). A cache hit reports the recorded call's cost."""
    latency_s: float = 0.0
    """Wall time of this call (a cache hit: the lookup time)."""
    recorded_latency_s: float | None = None
    """For a cache hit: the latency of the call when it was recorded."""
    cache_hit: bool = False
    cache_key: str | None = None
    attempts: int = 1
    """Provider attempts made (1 + retries); 0 for a cache hit."""
    outcome: Outcome = "answer"
    """The provider's verdict on the answer (a cache hit: the recorded one)."""
    outcome_detail: str = ""
    shared_hit: bool = False
    """A cache hit recorded for another episode (only in the shared ``prompt`` scope)."""
    notes: tuple[str, ...] = ()
    """What the router changed in the provider's answer (e.g. a negative token count dropped)."""
