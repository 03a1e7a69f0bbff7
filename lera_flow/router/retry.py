"""The retry policy of live model calls, on tenacity.

Retries ``ProviderError``s marked ``retryable`` up to ``settings.retries``
times. Each wait is exponential backoff with full jitter, and never shorter
than the server's ``Retry-After`` (a ``Retry-After`` longer than
``max_retry_after_s`` ends the retries at once). Every other error propagates.
"""

from __future__ import annotations

import logging
from typing import Any

from tenacity import RetryCallState, Retrying, stop_after_attempt, wait_random_exponential

from lera_flow.errors import ProviderError
from lera_flow.router.settings import RouterSettings


def _retry_after(exc: BaseException | None) -> float | None:
    return getattr(exc, "retry_after_s", None)


def retrying(settings: RouterSettings, log: logging.Logger) -> Retrying:
    backoff = wait_random_exponential(multiplier=settings.backoff_initial_s, max=settings.backoff_max_s)

    def should_retry(state: RetryCallState) -> bool:
        exc = state.outcome.exception() if state.outcome else None
        if not (isinstance(exc, ProviderError) and exc.retryable):
            return False
        after = _retry_after(exc)
        return after is None or after <= settings.max_retry_after_s

    def wait(state: RetryCallState) -> float:
        exc = state.outcome.exception() if state.outcome else None
        seconds = float(backoff(state))
        after = _retry_after(exc)
        return max(seconds, after) if after is not None else seconds

    def before_sleep(state: RetryCallState) -> None:
        exc: Any = state.outcome.exception() if state.outcome else None
        sleep = state.next_action.sleep if state.next_action else 0.0
        log.info(
            "retrying %s (%s) in %.2fs after attempt %d: %s",
            getattr(exc, "provider", "?"), getattr(exc, "model", "?"), sleep,
            state.attempt_number, type(exc).__name__,
        )

    return Retrying(
        stop=stop_after_attempt(settings.retries + 1),
        wait=wait,
        retry=should_retry,
        before_sleep=before_sleep,
        reraise=True,
    )
