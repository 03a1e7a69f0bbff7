"""Bounds on one model call: the whole call ends by its deadline, and its answer has a size limit.

An HTTP timeout bounds each read, so a server that drips one byte a second never
times out. ``call_within`` runs a provider call on its own thread and stops waiting
at the deadline; ``BoundedTransport`` (the httpx transport litellm's OpenAI-style
calls go through) ends the dripping read itself and refuses an answer over
``MAX_ANSWER_BYTES``. Not for retries or limits: those are the router's.
"""

from __future__ import annotations

import contextvars
import threading
import time
from typing import Callable, Iterator, TypeVar

import httpx

T = TypeVar("T")
MAX_ANSWER_BYTES = 16 * 1024 * 1024
"""The largest model answer read (a plan and its prose are a few kB)."""
_CALL = threading.local()
"""The deadline and the refusal reason of the call running on this thread."""


class AnswerRefused(httpx.TransportError):
    """An answer over the size limit, or still arriving at the call's deadline."""


def refusal() -> tuple[str, bool] | None:
    """Why the transport ended this thread's current call, if it did: (reason, timed out)."""
    return getattr(_CALL, "refusal", None)


def call_within(timeout_s: float, call: Callable[[], T], on_timeout: Callable[[], BaseException]) -> T:
    """``call()`` on a daemon thread, its result or its exception; ``on_timeout()`` is raised
    when it has not returned after ``timeout_s`` (its reads end at the same deadline)."""
    deadline = time.monotonic() + timeout_s
    outcome: list[tuple[bool, object]] = []
    done = threading.Event()
    context = contextvars.copy_context()

    def work() -> None:
        _CALL.deadline, _CALL.refusal = deadline, None
        try:
            outcome.append((True, context.run(call)))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            outcome.append((False, exc))
        finally:
            _CALL.deadline = None
            done.set()

    threading.Thread(target=work, name="lera-flow-model-call", daemon=True).start()
    if not done.wait(timeout_s):
        raise on_timeout()
    ok, value = outcome[0]
    if not ok:
        raise value  # type: ignore[misc]
    return value  # type: ignore[return-value]


class _BoundedStream(httpx.SyncByteStream):
    def __init__(self, stream: httpx.SyncByteStream, deadline: float | None, max_bytes: int) -> None:
        self._stream, self._deadline, self._max_bytes = stream, deadline, max_bytes

    def __iter__(self) -> Iterator[bytes]:
        received = 0
        for chunk in self._stream:
            received += len(chunk)
            if received > self._max_bytes:
                raise _refuse(f"the answer is over {self._max_bytes:,} bytes")
            if self._deadline is not None and time.monotonic() > self._deadline:
                raise _refuse("the answer was still arriving at the call's deadline", timed_out=True)
            yield chunk

    def close(self) -> None:
        self._stream.close()


def _refuse(reason: str, *, timed_out: bool = False) -> AnswerRefused:
    _CALL.refusal = (reason, timed_out)
    return AnswerRefused(reason)


class BoundedTransport(httpx.BaseTransport):
    """An httpx transport whose answers end by the thread's call deadline and stay under a size."""

    def __init__(self, inner: httpx.BaseTransport | None = None, max_bytes: int = MAX_ANSWER_BYTES) -> None:
        self._inner = inner or httpx.HTTPTransport()
        self._max_bytes = max_bytes

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        deadline = getattr(_CALL, "deadline", None)
        if deadline is not None:  # no single wait (connect, write, read) outlasts the call
            left = max(deadline - time.monotonic(), 0.001)
            request.extensions["timeout"] = {
                phase: min(value, left) if value is not None else left
                for phase, value in {**dict.fromkeys(("connect", "read", "write", "pool")),
                                     **request.extensions.get("timeout", {})}.items()
            }
        response = self._inner.handle_request(request)
        declared = response.headers.get("content-length", "")
        if declared.isdigit() and int(declared) > self._max_bytes:
            response.close()
            raise _refuse(f"the answer declares {int(declared):,} bytes; the limit is {self._max_bytes:,}")
        assert isinstance(response.stream, httpx.SyncByteStream)
        return httpx.Response(
            response.status_code, headers=response.headers, request=request, extensions=response.extensions,
            stream=_BoundedStream(response.stream, deadline, self._max_bytes),
        )

    def close(self) -> None:
        self._inner.close()


def bounded_client() -> httpx.Client:
    """The httpx client litellm's OpenAI-style calls share (``litellm.client_session``)."""
    return httpx.Client(transport=BoundedTransport(), follow_redirects=True)
