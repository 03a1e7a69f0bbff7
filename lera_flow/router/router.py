"""The router: the one seam through which every model call of a pipeline goes.

``Router.complete(request)`` picks the provider from the model string (one
registered by name, ``lera_flow.providers`` entry points and ``reference``
among them; ``scripted``; else litellm), computes the call's identity
(``cache.keys.CallIdentity``: the address from ``router.address``, the
request's sample unless the scope is ``prompt``), consults the response cache
by mode, makes one provider call per identity in flight (the others wait for
its answer), enforces the budget, holds a per-provider concurrency slot per attempt,
retries retryable failures (exponential backoff with jitter, at least the
server's ``Retry-After``) and accounts tokens and cost. What a model says has the
known secrets masked before anything stores or returns it. Thread-safe.
"""

from __future__ import annotations

import logging
import time
from typing import Any, Mapping

from lera_flow.cache.keys import CallIdentity, call_identity
from lera_flow.cache.modes import may_call, reads, writes
from lera_flow.cache.response_store import CachedResponse, ResponseCache
from lera_flow.errors import CacheMiss, ProviderError, UsageError
from lera_flow.messages import ReferenceHints
from lera_flow.redaction import mask_secrets
from lera_flow.router.accounting import Accounting, AccountingTotals
from lera_flow.router.address import call_address
from lera_flow.router.model_ref import SCRIPTED, model_ref
from lera_flow.router.provider import Provider
from lera_flow.router.provider_limits import ConcurrencyLimits
from lera_flow.router.registry import provider_factory
from lera_flow.router.request import Completion, CompletionRequest, ProviderReply
from lera_flow.router.settings import RouterSettings

log = logging.getLogger("lera_flow.router")


def provider_of(model: str) -> str:
    """The provider part of a model string: ``openai/gpt-4o`` -> ``openai``."""
    return model_ref(model).provider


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
        self._providers: dict[str, Provider] = {}
        self._litellm: Provider | None = None
        if self.settings.scripted_replies:
            from lera_flow.router.scripted import ScriptedProvider

            self._providers["scripted"] = ScriptedProvider.from_file(self.settings.scripted_replies)
        self._providers.update(providers or {})
        api_key = self.settings.api_key
        self._secrets: tuple[str, ...] = (api_key.get_secret_value(),) if api_key is not None else ()

    def mask(self, *secrets: str | None) -> None:
        """Mask these values too in every model output (the service adds its token); the
        configured key and the secret environment variables are always masked."""
        self._secrets += tuple(s for s in secrets if s)

    # -- providers ---------------------------------------------------------
    def register(self, prefix: str, provider: Provider) -> None:
        """Serve model strings ``prefix`` and ``prefix/...`` with ``provider``."""
        self._providers[prefix] = provider

    def provider_for(self, model: str) -> tuple[str, Provider]:
        ref = model_ref(model)
        name = ref.provider
        provider = self._providers.get(model) or self._providers.get(name)
        if provider is not None:
            return name, provider
        if name == SCRIPTED:
            if not ref.reads_a_file:
                raise UsageError(
                    "model 'scripted' needs replies: register a ScriptedProvider, set "
                    "RouterSettings.scripted_replies, or use 'scripted/<file.yaml>'"
                )
            from lera_flow.router.scripted import ScriptedProvider

            provider = ScriptedProvider.from_file(ref.name)
            self._providers[model] = provider
            return name, provider
        factory = provider_factory(name)  # built-in or third-party, by entry point
        if factory is not None:
            provider = self._providers.setdefault(name, factory(self.settings))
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
    def identity(self, name: str, provider: Provider, request: CompletionRequest,
                 hints: ReferenceHints | None) -> CallIdentity:
        """The call's identity: what decides its answer, where it goes and which sample it is."""
        shared = self.settings.cache_scope == "prompt"
        return call_identity(
            provider=name,
            model=request.model,
            messages=request.messages,
            decoding=request.decoding.model_dump(),
            template_hash=request.template_hash,
            schema_hash=request.schema_hash,
            hints=hints,
            address={} if provider.local else call_address(name, request.model, self.settings),
            sample=None if shared else request.sample,
            draw=request.draw,
        )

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
        if cache is None or mode == "off":
            return self._fresh(name, provider, request, started, None, None)
        identity = self.identity(name, provider, request, hints)
        key = identity.key()
        if reads(mode):
            hit = self._lookup(cache, key, request, started)
            if hit is not None:
                return hit
        if not may_call(mode):
            raise CacheMiss(stage=request.stage, key=key, model=request.model, sample=request.sample)
        if provider.local or not reads(mode):
            return self._fresh(name, provider, request, started, identity, cache)
        with cache.single_flight(key, self._call_bound_s()):  # one provider call per identity in flight
            hit = self._lookup(cache, key, request, started)  # answered while this call waited
            if hit is not None:
                return hit
            return self._fresh(name, provider, request, started, identity, cache)

    def _lookup(self, cache: ResponseCache, key: str, request: CompletionRequest,
                started: float) -> Completion | None:
        hit = cache.get(key)
        if hit is None:
            return None
        shared = request.sample is not None and not request.sample.same_episode(hit.recorded_for)
        completion = _from_cache(hit, key, time.perf_counter() - started, shared,
                                 text=mask_secrets(hit.text, self._secrets))
        self.accounting.record(completion)
        return completion

    def _call_bound_s(self) -> float:
        """The longest one call may take with its retries (how long its in-flight lock lives)."""
        s = self.settings
        return s.timeout_s * (s.retries + 1) + s.backoff_max_s * s.retries + 30.0

    def _fresh(self, name: str, provider: Provider, request: CompletionRequest, started: float,
               identity: CallIdentity | None, cache: ResponseCache | None) -> Completion:
        """Call the provider; store the answer when the mode writes. Errors are never stored."""
        reply, attempts = self._call(name, provider, request)
        latency = time.perf_counter() - started
        usage, notes = checked_usage(reply)
        completion = Completion(
            text=mask_secrets(reply.text, self._secrets),  # before the cache, a record or an answer
            provider=name,
            model=request.model,
            model_id=reply.model_id,
            **usage,
            latency_s=latency,
            cache_key=identity.key() if identity is not None else None,
            attempts=attempts,
            outcome=reply.outcome,
            outcome_detail=reply.outcome_detail,
            notes=notes,
        )
        if cache is not None and identity is not None and writes(cache.mode):
            cache.put(
                identity.key(),
                CachedResponse(
                    **completion.model_dump(include=_STORED_FIELDS),
                    stage=request.stage,
                    latency_s=round(latency, 6),
                    created_at=CachedResponse.now(),
                    identity=identity,
                    recorded_for=request.sample,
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
        try:
            for attempt in retrying(self.settings, log):
                with attempt:
                    attempts += 1
                    with self.limiter.slot(name):
                        reply = provider.complete(request, provider=name)
        except ProviderError as exc:
            exc.attempts = attempts  # type: ignore[attr-defined]  # made, though none answered
            raise
        return reply, attempts


_STORED_FIELDS = {"text", "provider", "model", "model_id", "prompt_tokens", "completion_tokens", "cost_usd",
                  "outcome", "outcome_detail", "notes"}
"""What a cache value copies from a fresh ``Completion`` (the rest is per call)."""


def checked_usage(reply: ProviderReply) -> tuple[dict[str, Any], tuple[str, ...]]:
    """The reply's token counts and cost, a negative one dropped (unknown) with a note."""
    usage: dict[str, Any] = {"prompt_tokens": reply.prompt_tokens, "completion_tokens": reply.completion_tokens,
                             "cost_usd": reply.cost_usd}
    notes = []
    for field, value in usage.items():
        if value is not None and value < 0:
            usage[field] = None
            notes.append(f"the provider reported {field} = {value:g}; recorded as unknown")
    return usage, tuple(notes)


def _from_cache(hit: CachedResponse, key: str, lookup_s: float, shared: bool, *, text: str) -> Completion:
    return Completion(
        text=text,
        provider=hit.provider,
        model=hit.model,
        model_id=hit.model_id,
        prompt_tokens=hit.prompt_tokens,
        completion_tokens=hit.completion_tokens,
        cost_usd=hit.cost_usd,
        latency_s=lookup_s,
        recorded_latency_s=hit.latency_s,
        cache_hit=True,
        cache_key=key,
        attempts=0,
        outcome=hit.outcome,
        outcome_detail=hit.outcome_detail,
        shared_hit=shared,
        notes=hit.notes,
    )

