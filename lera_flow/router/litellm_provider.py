"""The provider for every real model: one ``litellm.completion`` call per attempt.

litellm is imported on the first call only (it takes seconds), with its local
cost map and Anthropic header table so it never touches the network on its own. One attempt per call:
retries, limits and the budget are the router's job. Hints are never sent.
Images go out as base64 PNG data URLs in OpenAI-style content parts. An
``openai/<name>`` model at an ``api_base`` with no key anywhere gets a
placeholder key (local OpenAI-compatible servers rarely check one).
"""

from __future__ import annotations

import os
import threading
from typing import Any

from lera_flow.errors import ProviderError
from lera_flow.messages import ChatMessage, ImagePart
from lera_flow.router.litellm_errors import map_litellm_error
from lera_flow.router.request import CompletionRequest, ProviderReply
from lera_flow.router.settings import RouterSettings

PLACEHOLDER_KEY = "no-key"
_IMPORT_LOCK = threading.Lock()
_LITELLM: Any = None


def import_litellm() -> Any:
    """litellm, imported once with a local cost map and no debug banners."""
    global _LITELLM
    if _LITELLM is None:
        with _IMPORT_LOCK:
            if _LITELLM is None:
                os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
                # litellm fetches Anthropic's beta-header table from GitHub on the first call unless told
                os.environ.setdefault("LITELLM_LOCAL_ANTHROPIC_BETA_HEADERS", "True")
                import litellm

                litellm.suppress_debug_info = True
                litellm.telemetry = False
                _LITELLM = litellm
    return _LITELLM


def warm_litellm() -> None:
    """Run one offline mock completion: litellm's first call builds much more (about
    0.5-2 s of CPU), which would otherwise land inside the first episode."""
    try:
        import_litellm().completion(
            model="openai/warm-up", messages=[{"role": "user", "content": "warm-up"}],
            mock_response="ok", api_key="none",
        )
    except Exception:  # noqa: BLE001 - best effort: a failed warm-up only costs time later
        pass


def to_openai_messages(messages: tuple[ChatMessage, ...]) -> list[dict[str, Any]]:
    """OpenAI chat format; text-only messages as plain strings (widest server support)."""
    out: list[dict[str, Any]] = []
    for message in messages:
        if not message.images:
            out.append({"role": message.role, "content": message.text})
            continue
        parts: list[dict[str, Any]] = []
        for part in message.content:
            if isinstance(part, ImagePart):
                parts.append({"type": "image_url", "image_url": {"url": part.image.data_url()}})
            else:
                parts.append({"type": "text", "text": part.text})
        out.append({"role": message.role, "content": parts})
    return out


class LiteLLMProvider:
    """Calls ``litellm.completion`` for model strings like ``openai/gpt-4o``."""

    cacheable = True
    local = False

    def __init__(self, settings: RouterSettings) -> None:
        self._settings = settings

    def complete(self, request: CompletionRequest, *, provider: str) -> ProviderReply:
        litellm = import_litellm()
        settings = self._settings
        secret = settings.api_key.get_secret_value() if settings.api_key else None
        kwargs: dict[str, Any] = {
            "model": request.model,
            "messages": to_openai_messages(request.messages),
            "max_tokens": request.decoding.max_tokens,
            "timeout": settings.timeout_s,
            "max_retries": 0,  # the router retries (one policy for every provider)
            "num_retries": 0,
            "drop_params": True,
        }
        if request.decoding.temperature is not None:  # None: the provider's default
            kwargs["temperature"] = request.decoding.temperature
        if request.decoding.top_p is not None:
            kwargs["top_p"] = request.decoding.top_p
        if request.decoding.seed is not None:
            kwargs["seed"] = request.decoding.seed
        if settings.api_base:
            kwargs["api_base"] = settings.api_base
        if secret:
            kwargs["api_key"] = secret
        elif settings.api_base and provider == "openai" and not os.environ.get("OPENAI_API_KEY"):
            kwargs["api_key"] = PLACEHOLDER_KEY
        try:
            response = litellm.completion(**kwargs)
        except ProviderError:
            raise
        except Exception as exc:  # noqa: BLE001 - every litellm failure is mapped
            raise map_litellm_error(exc, provider=provider, model=request.model, secret=secret) from None
        return self._reply(litellm, response, provider, request.model)

    @staticmethod
    def _reply(litellm: Any, response: Any, provider: str, model: str) -> ProviderReply:
        """The reply, with the provider's outcome: a refusal, a block or an empty answer is
        an answer too (recorded, never retried as a transient failure)."""
        from lera_flow.router.outcomes import response_outcome

        outcome, detail, text = response_outcome(response, provider)
        usage = getattr(response, "usage", None)
        return ProviderReply(
            text=text or "",
            model_id=str(getattr(response, "model", "") or ""),
            prompt_tokens=getattr(usage, "prompt_tokens", None),
            completion_tokens=getattr(usage, "completion_tokens", None),
            cost_usd=_cost(litellm, response),
            outcome=outcome,
            outcome_detail=detail,
        )


def _cost(litellm: Any, response: Any) -> float | None:
    """The call's cost in USD; None when litellm's cost map does not know the model.

    litellm prices every response as it logs it (``_hidden_params["response_cost"]``, None
    for an unmapped model); pricing it again costs a few ms of CPU per call, so that is
    done only for a response that carries no price."""
    hidden = getattr(response, "_hidden_params", None)
    if isinstance(hidden, dict) and "response_cost" in hidden:
        cost = hidden["response_cost"]
        return float(cost) if isinstance(cost, (int, float)) else None
    try:
        return float(litellm.completion_cost(completion_response=response))
    except Exception:  # noqa: BLE001 - litellm raises for models missing from its cost map
        return None
