"""Model-call limits shared by every worker process of a run.

The parent creates one ``multiprocessing.Manager`` semaphore per run (a
picklable proxy) and hands it to each worker's initializer; the worker's
router then draws its per-provider slots from it, so ``--max-concurrency N``
bounds the calls in flight across all processes, not per process.
"""

from __future__ import annotations

from typing import Any, Mapping

_SHARED: Mapping[str, Any] | None = None


def install_shared_limits(shared: Mapping[str, Any] | None) -> None:
    """Called in each worker (and in-process for ``--jobs 1``) before any episode."""
    global _SHARED
    _SHARED = shared


def current_limiter(max_concurrency: int) -> Any | None:
    """A ``ConcurrencyLimits`` drawing from the shared semaphores (other providers get
    ``max_concurrency`` per process), or None when none were installed."""
    if _SHARED is None:
        return None
    from lera_flow.router.limits import ConcurrencyLimits

    return ConcurrencyLimits(max_concurrency, shared=_SHARED)
