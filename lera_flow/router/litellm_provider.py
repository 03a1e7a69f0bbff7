"""The provider for every real model: one ``litellm.completion`` call per attempt.

litellm is imported on the first call only (it takes seconds), switched to its
bundled copies (cost map, Anthropic beta headers) so it never touches the network. One attempt per call:
retries, limits and the budget are the router's job. Hints are never sent.
Images go out as base64 PNG data URLs in OpenAI-style content parts. The
``api_base`` is normalised per provider family and a key goes only where
``keys.api_key_for`` allows.
The timeout bounds the whole call and answers have a size limit (``router/deadline.py``).
"""

from __future__ import annotations

import os
import threading
from typing import Any

from lera_flow.errors import BadResponseError, ProviderError, ProviderTimeout
from lera_flow.messages import ChatMessage, ImagePart
from lera_flow.router.families import family_of, normalise_api_base
from lera_flow.router.keys import api_key_for
from lera_flow.router.litellm_errors import map_litellm_error
from lera_flow.router.request import CompletionRequest, ProviderReply
from lera_flow.router.settings import RouterSettings, azure_api_version, price_of

_LOCAL_COPIES = ("LITELLM_LOCAL_MODEL_COST_MAP", "LITELLM_LOCAL_ANTHROPIC_BETA_HEADERS", "LITELLM_OFFLINE_MODE")
"""litellm's switches to its bundled copies (cost map, Anthropic beta headers, every other
catalogue it would fetch): a run talks to its provider and nothing else."""
_IMPORT_LOCK = threading.Lock()
_LITELLM: Any = None


def use_local_copies() -> None:
    """Before litellm is imported (here or in a forkserver): its bundled copies only."""
    for variable in _LOCAL_COPIES:
        os.environ.setdefault(variable, "True")


def import_litellm() -> Any:
    """litellm, imported once with a local cost map and no debug banners."""
    global _LITELLM
    if _LITELLM is None:
        with _IMPORT_LOCK:
            if _LITELLM is None:
                use_local_copies()
                import litellm

                litellm.suppress_debug_info = True
                litellm.telemetry = False
                from lera_flow.router.litellm_quiet import install

                install(litellm)  # no pricing or success log inside lera-flow's calls (litellm_quiet)
                if litellm.client_session is None:  # OpenAI-style calls: bounded in time and size
                    from lera_flow.router.deadline import bounded_client

                    litellm.client_session = bounded_client()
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


def wire_arguments(provider: str, settings: RouterSettings, model: str) -> dict[str, Any]:
    """Where the call goes and with which key: ``api_base`` normalised for the provider,
    the key allowed for that host (``keys``), Azure's API version."""
    out: dict[str, Any] = {}
    api_base = normalise_api_base(provider, settings.api_base)
    if api_base:
        out["api_base"] = api_base
    key = api_key_for(provider, settings, model)
    if key is not None:
        out["api_key"] = key
    if provider == "azure" and azure_api_version(settings):
        out["api_version"] = azure_api_version(settings)
    return out


def built_url(provider: str, api_base: str | None, model: str) -> str | None:
    """The URL litellm builds for this call (named when the server answers 404)."""
    family = family_of(provider)
    return family.url_for(api_base, model) if family is not None else None


class LiteLLMProvider:
    """Calls ``litellm.completion`` for model strings like ``openai/gpt-4o``."""

    cacheable = True
    local = False

    def __init__(self, settings: RouterSettings) -> None:
        self._settings = settings

    def complete(self, request: CompletionRequest, *, provider: str) -> ProviderReply:
        from lera_flow.router.deadline import call_within

        import_litellm()  # the first import takes seconds: not part of the call's time
        timeout = self._settings.timeout_s
        return call_within(timeout, lambda: self._complete(request, provider), lambda: ProviderTimeout(
            f"no complete answer within {timeout:g} s (--timeout)", provider=provider, model=request.model,
            retryable=True))

    def _complete(self, request: CompletionRequest, provider: str) -> ProviderReply:
        from lera_flow.router.deadline import refusal
        from lera_flow.router.litellm_quiet import call_cost, quiet_call

        litellm = import_litellm()
        settings = self._settings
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
        kwargs.update(wire_arguments(provider, settings, request.model))
        secret = kwargs.get("api_key")
        try:
            with quiet_call():  # litellm neither prices nor logs it: priced once below
                response = litellm.completion(**kwargs)
        except ProviderError:
            raise
        except Exception as exc:  # noqa: BLE001 - every litellm failure is mapped
            refused = refusal()  # the bounded transport ended the answer: say why
            if refused is not None:
                reason, timed_out = refused
                error = ProviderTimeout if timed_out else BadResponseError
                raise error(reason, provider=provider, model=request.model, retryable=timed_out) from None
            raise map_litellm_error(
                exc, provider=provider, model=request.model, secret=secret,
                url=built_url(provider, settings.api_base, request.model),
            ) from None
        reply = self._reply(response, provider)
        if request.model in settings.prices:  # the user's price wins over litellm's map
            cost = price_of(settings, request.model, reply.prompt_tokens, reply.completion_tokens)
        else:
            with quiet_call():
                cost = call_cost(litellm, response, request.model)
        return reply.model_copy(update={"cost_usd": cost})

    @staticmethod
    def _reply(response: Any, provider: str) -> ProviderReply:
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
            outcome=outcome,
            outcome_detail=detail,
        )

