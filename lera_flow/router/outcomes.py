"""What a litellm response is: an answer, the model's refusal, the provider's block, or nothing.

litellm turns every provider's native answer into an OpenAI-style response;
``response_outcome`` reads the traces each provider leaves there: OpenAI's
``refusal`` field and ``finish_reason: content_filter``, Anthropic's
``stop_reason: refusal`` (litellm maps it to ``content_filter`` and keeps the
native reason in ``provider_specific_fields``), Gemini's ``finishReason:
SAFETY`` (and its kin) and ``promptFeedback.blockReason``. Text that refuses in
words is recognised later, by the pipeline (``lera_flow.pipeline.answers``).
"""

from __future__ import annotations

from typing import Any

from lera_flow.router.request import Outcome

_BLOCKING_PROVIDERS = frozenset({"gemini", "vertex_ai", "vertex_ai_beta"})
"""Providers whose ``content_filter`` is a safety block, not the model declining."""


def _fields(*objects: Any) -> dict[str, Any]:
    merged: dict[str, Any] = {}
    for obj in objects:
        found = getattr(obj, "provider_specific_fields", None)
        if isinstance(found, dict):
            merged.update(found)
    return merged


def response_outcome(response: Any, provider: str) -> tuple[Outcome, str, str | None]:
    """(outcome, the provider's reason, the answer's text or None) of a litellm response."""
    try:
        choice = response.choices[0]
    except (AttributeError, IndexError, TypeError):
        return "empty", "the response has no choices", None
    message = getattr(choice, "message", None)
    text = getattr(message, "content", None)
    text = text if isinstance(text, str) else None
    finish = getattr(choice, "finish_reason", None)
    fields = _fields(choice, message)
    refusal = getattr(message, "refusal", None)
    if isinstance(refusal, str) and refusal.strip():
        return "refusal", f"refusal: {' '.join(refusal.split())[:200]}", text
    if fields.get("block_reason"):
        return "blocked", f"promptFeedback.blockReason: {fields['block_reason']}", text
    native = fields.get("stop_reason") or fields.get("native_finish_reason")
    if native == "refusal":
        return "refusal", "stop_reason: refusal", text
    if finish == "content_filter":
        if provider in _BLOCKING_PROVIDERS:
            return "blocked", f"finishReason: {native or 'content_filter'}", text
        return "refusal", f"finish_reason: content_filter{f' ({native})' if native else ''}", text
    if text is None or not text.strip():
        return "empty", f"finish_reason: {finish}" if finish else "no text content", text
    return "answer", "", text
