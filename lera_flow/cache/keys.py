"""Cache keys: sha256 of canonical JSON of everything that decides a model's answer.

A key covers provider, model, messages (each image replaced by the sha256 of
its bytes), decoding settings, the stage template hash and the action-schema
hash, the sample's draw index when a stage draws several answers, plus the
privileged hints for the ``reference`` provider. It never covers
API keys, ``api_base`` (a local server's port changes between runs) or headers:
those are not inputs of ``CompletionRequest`` at all.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any, Sequence

from lera_flow.messages import ChatMessage, ImagePart, ReferenceHints

KEY_VERSION = 1
"""Bumped when the key layout changes (old entries then simply miss)."""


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


def request_key(
    *,
    provider: str,
    model: str,
    messages: Sequence[ChatMessage],
    decoding: dict[str, Any],
    template_hash: str,
    schema_hash: str,
    hints: ReferenceHints | None = None,
    draw: int = 0,
) -> str:
    """The cache key of one call (a 64-character hex sha256)."""
    payload: dict[str, Any] = {
        "v": KEY_VERSION,
        "provider": provider,
        "model": model,
        "messages": canonical_messages(messages),
        "decoding": decoding,
        "template": template_hash,
        "schema": schema_hash,
    }
    if draw:  # a stage's second, third... sample (the first keeps the key it always had)
        payload["draw"] = draw
    if hints is not None:
        payload["hints"] = [list(hints.plan), list(hints.facts), hints.failure]
    return hashlib.sha256(canonical_json(payload).encode()).hexdigest()
