"""A call's identity and its cache key: sha256 of canonical JSON of everything that decides the answer.

``CallIdentity`` holds the provider, the resolved model, the address the call
went to (api base, Azure deployment and API version; see
``lera_flow.router.address``), the messages by digest (each image by the
sha256 of its bytes), the decoding settings, the template and schema hashes,
the privileged hints' digest (``reference`` only), the draw index of a stage
that draws several answers (``samples: N``) and a ``SampleIdentity``:
environment, task, run and the ordinal of this stage's call in the episode.
The sample is what makes ten runs of a task ten samples of a stochastic
model, and a recorded run replay exactly; the shared ``prompt`` scope leaves
it out. API keys and headers are never part of it.
"""

from __future__ import annotations

import hashlib
import json
import threading
from typing import Any, Literal, Sequence, get_args

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.messages import ChatMessage, ImagePart, ReferenceHints

KEY_VERSION = 2
"""Bumped when the identity layout changes (old entries then simply miss)."""

CacheScope = Literal["episode", "prompt"]
CACHE_SCOPES: tuple[str, ...] = get_args(CacheScope)
"""``episode``: each call of each episode is its own sample (the default); ``prompt``:
calls with equal prompts share one answer (runs are then not independent samples)."""


def canonical_json(value: Any) -> str:
    """Deterministic JSON: sorted keys, no spaces, UTF-8 kept as is."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def canonical_messages(messages: Sequence[ChatMessage]) -> list[list[Any]]:
    """Messages as plain lists, every image replaced by the sha256 of its bytes."""
    out: list[list[Any]] = []
    for message in messages:
        parts: list[list[str]] = []
        for part in message.content:
            if isinstance(part, ImagePart):
                parts.append(["image", part.image.sha256])
            else:
                parts.append(["text", part.text])
        out.append([message.role, parts])
    return out


def messages_digest(messages: Sequence[ChatMessage]) -> str:
    """sha256 of the canonical messages (images by hash)."""
    return hashlib.sha256(canonical_json(canonical_messages(messages)).encode()).hexdigest()


def hints_digest(hints: ReferenceHints) -> str:
    """sha256 of the privileged hints a ``reference`` call reads."""
    return hashlib.sha256(canonical_json([list(hints.plan), list(hints.facts), hints.failure]).encode()).hexdigest()


class SampleIdentity(BaseModel):
    """Which sample of the model a call is: episode (env, task, run) and the stage's call ordinal."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    env: str
    task: int
    run: int
    stage: str
    ordinal: int = Field(ge=0)
    """How many calls this stage made earlier in the same episode (re-asks included)."""

    def label(self) -> str:
        return f"task {self.task} run {self.run} ({self.env}), stage {self.stage!r} call {self.ordinal + 1}"

    def same_episode(self, other: "SampleIdentity | None") -> bool:
        return other is not None and (self.env, self.task, self.run) == (other.env, other.task, other.run)


class EpisodeCalls:
    """Counts one episode's calls per stage and names each call's ``SampleIdentity``."""

    def __init__(self, env: str, task: int, run: int) -> None:
        self.env, self.task, self.run = env, task, run
        self._counts: dict[str, int] = {}
        self._lock = threading.Lock()

    def next(self, stage: str) -> SampleIdentity:
        with self._lock:
            ordinal = self._counts.get(stage, 0)
            self._counts[stage] = ordinal + 1
        return SampleIdentity(env=self.env, task=self.task, run=self.run, stage=stage, ordinal=ordinal)


class CallIdentity(BaseModel):
    """Everything that decides a call's answer; its ``key()`` is the cache key."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    version: int = KEY_VERSION
    provider: str
    model: str
    address: dict[str, str] = Field(default_factory=dict)
    """Where the call went (``lera_flow.router.address.call_address``); empty for in-process providers."""
    messages_sha256: str
    decoding: dict[str, Any] = Field(default_factory=dict)
    template_sha256: str = ""
    schema_sha256: str = ""
    hints_sha256: str | None = None
    sample: SampleIdentity | None = None
    """None in the shared ``prompt`` scope and for calls outside a run (``replan``, ``serve``)."""
    draw: int = Field(0, ge=0)
    """Which of a voting stage's answers this is (0: the first or only one); it keeps
    the samples of one stage call apart in every scope, in a run or not."""

    def key(self) -> str:
        """The cache key (a 64-character hex sha256)."""
        # a first or only answer keeps the key it had before draws existed
        fields = self.model_dump(mode="json", exclude={"draw"} if not self.draw else None)
        return hashlib.sha256(canonical_json(fields).encode()).hexdigest()


def call_identity(
    *,
    provider: str,
    model: str,
    messages: Sequence[ChatMessage],
    decoding: dict[str, Any],
    template_hash: str,
    schema_hash: str,
    hints: ReferenceHints | None = None,
    address: dict[str, str] | None = None,
    sample: SampleIdentity | None = None,
    draw: int = 0,
) -> CallIdentity:
    return CallIdentity(
        provider=provider,
        model=model,
        address=dict(address or {}),
        messages_sha256=messages_digest(messages),
        decoding=decoding,
        template_sha256=template_hash,
        schema_sha256=schema_hash,
        hints_sha256=hints_digest(hints) if hints is not None else None,
        sample=sample,
        draw=draw,
    )


def request_key(**parts: Any) -> str:
    """The cache key of one call (see ``call_identity`` for the parts)."""
    return call_identity(**parts).key()
