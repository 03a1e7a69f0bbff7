"""Per-provider concurrency limits for model calls.

``ConcurrencyLimits`` hands out one semaphore per provider (``openai``,
``gemini``, ...), created on first use with ``max_concurrency`` slots. To share
a limit across worker processes, pass semaphores that live outside the
process, e.g. ``multiprocessing.Manager().BoundedSemaphore(n)`` (picklable
proxies) keyed by provider, or under ``"*"`` for every provider.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from typing import Iterator, Mapping, Protocol

from lera_flow.defaults import MAX_CONCURRENCY


class SemaphoreLike(Protocol):
    """What a limit needs: ``threading``/``multiprocessing`` semaphores both fit."""

    def acquire(self, blocking: bool = True, timeout: float | None = None) -> bool: ...

    def release(self) -> None: ...


class ConcurrencyLimits:
    """At most ``max_concurrency`` calls in flight per provider; thread-safe."""

    def __init__(
        self,
        max_concurrency: int = MAX_CONCURRENCY,
        shared: Mapping[str, SemaphoreLike] | None = None,
    ) -> None:
        self.max_concurrency = max_concurrency
        self._semaphores: dict[str, SemaphoreLike] = dict(shared or {})
        self._lock = threading.Lock()

    def semaphore(self, provider: str) -> SemaphoreLike:
        sem = self._semaphores.get(provider) or self._semaphores.get("*")
        if sem is not None:
            return sem
        with self._lock:
            if provider not in self._semaphores:
                self._semaphores[provider] = threading.BoundedSemaphore(self.max_concurrency)
            return self._semaphores[provider]

    @contextmanager
    def slot(self, provider: str) -> Iterator[None]:
        """Hold one of ``provider``'s slots for the duration of a call."""
        sem = self.semaphore(provider)
        sem.acquire()
        try:
            yield
        finally:
            sem.release()
