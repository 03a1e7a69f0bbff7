"""Concurrency limits: one semaphore per provider, or the injected shared ones."""

from __future__ import annotations

import threading

from lera_flow.router.provider_limits import ConcurrencyLimits


def test_one_semaphore_per_provider() -> None:
    limits = ConcurrencyLimits(2)
    assert limits.semaphore("openai") is limits.semaphore("openai")
    assert limits.semaphore("openai") is not limits.semaphore("gemini")


def test_shared_semaphores_take_precedence() -> None:
    shared = threading.BoundedSemaphore(1)
    special = threading.BoundedSemaphore(3)
    limits = ConcurrencyLimits(8, shared={"*": shared, "ollama": special})
    assert limits.semaphore("openai") is shared and limits.semaphore("ollama") is special
    with limits.slot("openai"):
        assert not shared.acquire(blocking=False)
    assert shared.acquire(blocking=False)
    shared.release()
