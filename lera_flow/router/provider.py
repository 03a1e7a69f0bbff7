"""What a provider is to the router: one method that answers one request.

``local`` providers (``reference``, ``scripted``) run in-process: no budget,
no concurrency slot, no retries. ``cacheable`` says whether the response
cache may store and replay their answers.
"""

from __future__ import annotations

from typing import Protocol

from lera_flow.router.model_ref import IN_PROCESS_PROVIDERS
from lera_flow.router.request import CompletionRequest, ProviderReply

__all__ = ["IN_PROCESS_PROVIDERS", "Provider"]


class Provider(Protocol):
    cacheable: bool
    local: bool
    """Answered in this process (no network): no call slot, no budget."""
    # Optional: ``privileged: bool = False`` -- the provider reads the request's
    # privileged context (the built-in ``reference``); every other provider gets
    # the request with it stripped.

    def complete(self, request: CompletionRequest, *, provider: str) -> ProviderReply:
        """One attempt; raise a ``ProviderError`` (with ``retryable``) on failure."""
        ...
