"""What a lera-flow server admits: calls in flight (429 past the limit) and body size (413).

``Gate`` counts replans in flight against the limit and refuses the next one
with ``ServiceBusy`` and a ``Retry-After`` from recent latencies (their median), or with
``ServiceUnavailable`` once the server drains for shutdown (and, once the drain
gives up on them, for the calls still in flight). ``BodyLimit`` is
ASGI middleware that refuses a body over the limit, by its ``Content-Length``
or while it streams in.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any, Awaitable, Callable

from lera_flow.errors import RequestTooLarge, ServiceBusy, ServiceUnavailable
from lera_flow.http_common.error_status import send_error

LATENCY_WINDOW = 51
"""How many recent latencies the Retry-After estimate looks at."""
DRAIN_RETRY_AFTER_S = 2.0
"""What a draining server tells callers to wait (longer than its quiet period, so that
callers that honour it are asleep when the socket closes)."""


class Gate:
    """Admission of calls: at most ``limit`` in flight; none once draining."""

    def __init__(self, limit: int) -> None:
        if limit < 1:
            raise ValueError("the limit of calls in flight must be at least 1")
        self.limit = limit
        self._lock = threading.Lock()
        self._in_flight = 0
        self._latencies: deque[float] = deque(maxlen=LATENCY_WINDOW)
        self._draining = False
        self._abandoned = False
        self._last_seen = time.monotonic()

    @property
    def in_flight(self) -> int:
        return self._in_flight

    @property
    def draining(self) -> bool:
        return self._draining

    def admit(self) -> None:
        """Take a slot, or raise ``ServiceUnavailable`` (draining) / ``ServiceBusy`` (full)."""
        with self._lock:
            if self._draining:
                raise ServiceUnavailable("the service is shutting down", retry_after_s=DRAIN_RETRY_AFTER_S)
            if self._in_flight >= self.limit:
                raise ServiceBusy(
                    f"all {self.limit} slots for calls in flight are taken; retry later",
                    retry_after_s=self._typical_latency_s(),
                )
            self._in_flight += 1

    def release(self, latency_s: float | None = None) -> None:
        """Give a slot back; ``latency_s`` joins the recent latencies behind Retry-After."""
        with self._lock:
            self._in_flight -= 1
            if latency_s is not None:
                self._latencies.append(latency_s)

    def _typical_latency_s(self) -> float:
        """The median of recent latencies (one slow outlier does not move it); 1 s before any."""
        if not self._latencies:
            return 1.0
        ordered = sorted(self._latencies)
        return ordered[len(ordered) // 2]

    def touch(self) -> None:
        """Note that a request arrived (the drain waits for a quiet moment)."""
        self._last_seen = time.monotonic()

    def start_draining(self) -> None:
        with self._lock:
            self._draining = True

    @property
    def abandoned(self) -> bool:
        """The drain gave up on the calls still in flight (their requests get 503 now)."""
        return self._abandoned

    def abandon(self) -> None:
        self._abandoned = True

    def wait_quiet(self, *, quiet_s: float, timeout_s: float, poll_s: float = 0.05) -> bool:
        """Block until nothing is in flight and no request arrived for ``quiet_s`` (True),
        or ``timeout_s`` passed (False)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self._in_flight == 0 and time.monotonic() - self._last_seen >= quiet_s:
                return True
            time.sleep(poll_s)
        return False


Scope = dict[str, Any]
Receive = Callable[[], Awaitable[dict[str, Any]]]
Send = Callable[[dict[str, Any]], Awaitable[None]]


def request_id_of(scope: Scope) -> str | None:
    state = scope.get("state")
    return state.get("request_id") if isinstance(state, dict) else None


class BodyLimit:
    """ASGI middleware: a request body over ``max_bytes`` is answered 413."""

    def __init__(self, app: Any, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    def _too_large(self, size: str) -> RequestTooLarge:
        return RequestTooLarge(f"the request body is {size}; the limit is {self.max_bytes:,} bytes")

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = dict(scope.get("headers") or ()).get(b"content-length")
        if declared is not None and declared.isdigit() and int(declared) > self.max_bytes:
            await send_error(send, self._too_large(f"{int(declared):,} bytes"), request_id=request_id_of(scope),
                             extra_headers=[("connection", "close")])
            return
        received = 0

        async def limited() -> dict[str, Any]:
            nonlocal received
            message = await receive()
            if message.get("type") == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise self._too_large(f"over {received:,} bytes")
            return message

        await self.app(scope, limited, send)
