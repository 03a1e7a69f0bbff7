"""The router: the one seam through which every model call of a pipeline goes.

``Router.complete(request)`` picks the provider from the model string
(``reference``, ``scripted``, else litellm), consults the response cache by
mode, enforces the budget, holds a per-provider concurrency slot per attempt,
retries retryable failures (exponential backoff with jitter, at least the
server's ``Retry-After``) and accounts tokens and cost. Thread-safe.
"""

from __future__ import annotations

import logging
import time
from typing import Mapping

from lera_flow.cache.keys import request_key
from lera_flow.cache.modes import may_call, reads, writes
from lera_flow.cache.store import CachedResponse, ResponseCache
from lera_flow.errors import CacheMiss, UsageError
from lera_flow.router.accounting import Accounting, AccountingTotals
from lera_flow.router.limits import ConcurrencyLimits
from lera_flow.router.provider import Provider
from lera_flow.router.reference import ReferenceProvider
from lera_flow.router.request import Completion, CompletionRequest, ProviderReply
from lera_flow.router.settings import RouterSettings

log = logging.getLogger("lera_flow.router")


def provider_of(model: str) -> str:
    """The provider part of a model string: ``openai/gpt-4o`` -> ``openai``."""
    head, sep, _ = model.partition("/")
    return head if sep else model


class Router:
    """Routes ``CompletionRequest``s to providers, through the cache and the limits."""

    def __init__(
        self,
        settings: RouterSettings | None = None,
        cache: ResponseCache | None = None,
        *,
        limiter: ConcurrencyLimits | None = None,
        accounting: Accounting | None = None,
        providers: Mapping[str, Provider] | None = None,
    ) -> None:
        self.settings = settings or RouterSettings()
        self.cache = cache
        self.limiter = limiter or ConcurrencyLimits(self.settings.max_concurrency)
        self.accounting = accounting or Accounting(self.settings.budget_usd, self.settings.max_calls)
        self._providers: dict[str, Provider] = {"reference": ReferenceProvider()}
        self._litellm: Provider | None = None
        if self.settings.scripted_replies:
            from lera_flow.router.scripted import ScriptedProvider

            self._providers["scripted"] = ScriptedProvider.from_file(self.settings.scripted_replies)
        self._providers.update(providers or {})

    # -- providers ---------------------------------------------------------
    def register(self, prefix: str, provider: Provider) -> None:
        """Serve model strings ``prefix`` and ``prefix/...`` with ``provider``."""
        self._providers[prefix] = provider

    def provider_for(self, model: str) -> tuple[str, Provider]:
        name = provider_of(model)
        provider = self._providers.get(model) or self._providers.get(name)
        if provider is not None:
            return name, provider
        if name == "scripted":
            rest = model.partition("/")[2]
            if not rest:
                raise UsageError(
                    "model 'scripted' needs replies: register a ScriptedProvider, set "
                    "RouterSettings.scripted_replies, or use 'scripted/<file.yaml>'"
                )
            from lera_flow.router.scripted import ScriptedProvider

            provider = ScriptedProvider.from_file(rest)
            self._providers[model] = provider
            return name, provider
        if self._litellm is None:
            from lera_flow.router.litellm_provider import LiteLLMProvider

            self._litellm = LiteLLMProvider(self.settings)
        return name, self._litellm

    def fan_out(self, model: str) -> int:
        """How many calls to ``model`` are worth starting at once (samples, independent
        stages): 1 for a local provider, which answers in order in the calling thread;
        else the calls-in-flight limit, which each call still waits for."""
        _, provider = self.provider_for(model)
        return 1 if getattr(provider, "local", False) else self.limiter.max_concurrency

    @property
    def totals(self) -> AccountingTotals:
        """Tokens, cost, calls and cache hits so far."""
        return self.accounting.totals()

    # -- the call ----------------------------------------------------------
    def complete(self, request: CompletionRequest) -> Completion:
        started = time.perf_counter()
        name, provider = self.provider_for(request.model)
        if getattr(provider, "privileged", False):
            hints = request.privileged.hints() if request.privileged is not None else None
        else:  # no other provider ever sees the privileged context
            hints = None
            if request.privileged is not None:
                request = request.model_copy(update={"privileged": None})
        cache = self.cache if (self.cache is not None and provider.cacheable) else None
        mode = cache.mode if cache is not None else "off"
        key: str | None = None
        if cache is not None and mode != "off":
            key = request_key(
                provider=name,
                model=request.model,
                messages=request.messages,
                decoding=request.decoding.model_dump(),
                template_hash=request.template_hash,
                schema_hash=request.schema_hash,
                hints=hints,
                draw=request.draw,
            )
            if reads(mode):
                hit = cache.get(key)
                if hit is not None:
                    completion = _from_cache(hit, name, request.model, key, time.perf_counter() - started)
                    self.accounting.record(completion)
                    return completion
            if not may_call(mode):
                raise CacheMiss(stage=request.stage, key=key, model=request.model)
        reply, attempts = self._call(name, provider, request)
        latency = time.perf_counter() - started
        completion = Completion(
            text=reply.text,
            provider=name,
            model=request.model,
            model_id=reply.model_id,
            prompt_tokens=reply.prompt_tokens,
            completion_tokens=reply.completion_tokens,
            cost_usd=reply.cost_usd,
            latency_s=latency,
            cache_key=key,
            attempts=attempts,
        )
        if cache is not None and key is not None and writes(mode):
            cache.put(
                key,
                CachedResponse(
                    **completion.model_dump(include=_STORED_FIELDS),
                    stage=request.stage,
                    latency_s=round(latency, 6),
                    created_at=CachedResponse.now(),
                ),
            )
        self.accounting.record(completion, reserved=not provider.local)
        return completion

    def _call(self, name: str, provider: Provider, request: CompletionRequest) -> tuple[ProviderReply, int]:
        if provider.local:
            return provider.complete(request, provider=name), 1
        self.accounting.check_budget(provider=name, model=request.model)
        try:
            return self._call_with_retries(name, provider, request)
        except BaseException:
            self.accounting.release()
            raise

    def _call_with_retries(
        self, name: str, provider: Provider, request: CompletionRequest
    ) -> tuple[ProviderReply, int]:
        from lera_flow.router.retry import retrying

        attempts = 0
        for attempt in retrying(self.settings, log):
            with attempt:
                attempts += 1
                with self.limiter.slot(name):
                    reply = provider.complete(request, provider=name)
        return reply, attempts


_STORED_FIELDS = {"text", "provider", "model", "model_id", "prompt_tokens", "completion_tokens", "cost_usd"}
"""What a cache value copies from a fresh ``Completion`` (the rest is per call)."""


def _from_cache(hit: CachedResponse, provider: str, model: str, key: str, lookup_s: float) -> Completion:
    return Completion(
        text=hit.text,
        provider=provider,
        model=model,
        model_id=hit.model_id,
        prompt_tokens=hit.prompt_tokens,
        completion_tokens=hit.completion_tokens,
        cost_usd=hit.cost_usd,
        latency_s=lookup_s,
        recorded_latency_s=hit.latency_s,
        cache_hit=True,
        cache_key=key,
        attempts=0,
    )

