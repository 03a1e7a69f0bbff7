"""From a ``LeraFlowError`` to an HTTP status and a typed ``ErrorBody``, redacted.

One table says which status each class of the library's exception tree gets
(a user's mistake 422, a model's bad answer 502, a timeout 504, ...); the body
carries the class name so that a client re-raises the same exception
(``lera_flow.errors.error_from_name``). ``send_error`` answers from plain ASGI
middleware, which runs outside FastAPI's exception handlers.
"""

from __future__ import annotations

import json
import math
from typing import Any, Awaitable, Callable, Iterable, Sequence

from lera_flow.errors import (
    BudgetExceeded,
    CacheError,
    CacheMiss,
    ConfigError,
    ImageError,
    LeraFlowError,
    NoAnswer,
    PlanError,
    ProviderError,
    ProviderTimeout,
    ServiceBusy,
    ServiceError,
    ServiceUnavailable,
    UsageError,
)
from lera_flow.http_common.error_body import ErrorBody, ErrorDetail, error_attributes
from lera_flow.pipeline.result import StageRecord
from lera_flow.redaction import redact

_STATUS: tuple[tuple[type[BaseException], int], ...] = (
    (ImageError, 422),
    (UsageError, 422),
    (ConfigError, 500),  # a pipeline or stage file on the server is broken
    (PlanError, 502),  # the model's answer was no valid plan after the re-asks
    (NoAnswer, 502),  # the model refused, the provider blocked it, or the answer was empty
    (ProviderTimeout, 504),
    (BudgetExceeded, 402),
    (ProviderError, 502),
    (CacheMiss, 409),  # replay mode and no stored answer for this request
    (CacheError, 500),
)
"""Most specific first; a ``ServiceError`` carries its own status; anything else is 500."""

INTERNAL = "ServiceError"
"""The type name of an error that is a bug (the body then says only where to look)."""


def http_status(exc: BaseException) -> int:
    explicit = getattr(exc, "http_status", None)
    if isinstance(explicit, int):
        return explicit
    if isinstance(exc, ServiceError):
        return exc.status
    for cls, status in _STATUS:
        if isinstance(exc, cls):
            return status
    return 500


def is_retryable(exc: BaseException) -> bool:
    if isinstance(exc, (ServiceBusy, ServiceUnavailable)):
        return True
    return bool(getattr(exc, "retryable", False))


def retry_after_header(seconds: float | None) -> list[tuple[str, str]]:
    """``Retry-After`` in whole seconds (HTTP allows no fractions), at least 1."""
    if seconds is None:
        return []
    return [("retry-after", str(max(1, math.ceil(seconds))))]


def error_body(
    exc: BaseException,
    *,
    request_id: str | None,
    secrets: Iterable[str | None] = (),
    stages: Sequence[StageRecord] = (),
) -> ErrorBody:
    """The body for ``exc``; a non-library exception (a bug) shows no internals."""
    secrets = tuple(secrets)
    if isinstance(exc, LeraFlowError):
        name, message = type(exc).__name__, str(exc)
        attributes = {k: redact(v, secrets) if isinstance(v, str) else v for k, v in error_attributes(exc).items()}
    else:
        name, attributes = INTERNAL, {}
        message = f"internal error ({type(exc).__name__}); the server's log has the traceback"
        if request_id:
            message += f" (request {request_id})"
    return ErrorBody(error=ErrorDetail(
        type=name,
        message=redact(message, secrets),
        status=http_status(exc),
        retryable=is_retryable(exc),
        retry_after_s=getattr(exc, "retry_after_s", None),
        request_id=request_id,
        attributes=attributes,
        stages=list(stages),
    ))


def error_headers(exc: BaseException) -> list[tuple[str, str]]:
    """``Retry-After`` when the error advises a wait (the request id is added by the tracer)."""
    return retry_after_header(getattr(exc, "retry_after_s", None))


Send = Callable[[dict[str, Any]], Awaitable[None]]


async def send_error(
    send: Send, exc: BaseException, *, request_id: str | None, secrets: Iterable[str | None] = (),
    extra_headers: Sequence[tuple[str, str]] = (),
) -> None:
    """Answer an ASGI HTTP request with the error body of ``exc``."""
    body = error_body(exc, request_id=request_id, secrets=secrets)
    data = json.dumps(body.model_dump(mode="json")).encode()
    headers = [("content-type", "application/json"), ("content-length", str(len(data)))]
    headers += error_headers(exc) + list(extra_headers)
    await send({
        "type": "http.response.start",
        "status": body.error.status,
        "headers": [(k.encode("latin-1"), v.encode("latin-1")) for k, v in headers],
    })
    await send({"type": "http.response.body", "body": data})
