"""Turn litellm's exceptions into lera-flow's ``ProviderError`` subclasses.

Each mapped error names the provider and model, says whether a retry may help
and carries ``retry_after_s`` when the server sent ``Retry-After``. Messages
are cut to their first line and scrubbed of the API key and of URL
credentials; the key is never part of any error.
"""

from __future__ import annotations

import email.utils
import json
import re
import time
from typing import Any

from lera_flow.redaction import redact
from lera_flow.errors import (
    AuthenticationError,
    BadResponseError,
    ProviderError,
    ProviderTimeout,
    ProviderUnavailable,
    RateLimitError,
)

_URL_QUERY = re.compile(r"(\w+://[^\s?`'\"]+)\?[^\s`'\"]*")


def scrub(text: str, secret: str | None = None) -> str:
    """One line of ``text`` without ``secret``, other secrets, URL credentials or queries."""
    line = text.strip().splitlines()[0] if text.strip() else ""
    line = redact(line, (secret,))
    line = _URL_QUERY.sub(r"\1", line)
    return line[:300]


def retry_after_seconds(exc: BaseException) -> float | None:
    """Seconds the server asked to wait (``Retry-After``/``retry-after-ms``), or None."""
    headers: Any = None
    response = getattr(exc, "response", None)
    if response is not None:
        headers = getattr(response, "headers", None)
    if not headers:
        headers = getattr(exc, "litellm_response_headers", None)
    if not headers:
        return None
    try:
        millis = headers.get("retry-after-ms")
        if millis is not None:
            return max(0.0, float(millis) / 1000.0)
        value = headers.get("retry-after")
    except (AttributeError, TypeError, ValueError):
        return None
    if value is None:
        return None
    try:
        return max(0.0, float(value))
    except ValueError:
        parsed = email.utils.parsedate_to_datetime(value) if value else None
        return None if parsed is None else max(0.0, parsed.timestamp() - time.time())


def _caused_by_bad_json(exc: BaseException) -> bool:
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        seen.add(id(current))
        if isinstance(current, json.JSONDecodeError):
            return True
        current = current.__cause__ or current.__context__
    text = str(exc)
    return "Expecting value" in text or "Unterminated string" in text or "JSONDecodeError" in text


def _missing_key(exc: BaseException) -> bool:
    text = str(exc)
    return "Missing credentials" in text or "api_key client option must be set" in text


def map_litellm_error(
    exc: BaseException, *, provider: str, model: str, secret: str | None = None
) -> ProviderError:
    """The ``ProviderError`` for an exception raised by ``litellm.completion``."""
    import litellm

    message = scrub(str(exc), secret) or type(exc).__name__
    kind: type[ProviderError]
    retryable: bool
    if isinstance(exc, (litellm.AuthenticationError, litellm.PermissionDeniedError)) or _missing_key(exc):
        kind, retryable = AuthenticationError, False
    elif isinstance(exc, litellm.RateLimitError):
        kind, retryable = RateLimitError, True
    elif isinstance(exc, litellm.Timeout):
        kind, retryable = ProviderTimeout, True
    elif isinstance(exc, (litellm.ContextWindowExceededError, litellm.ContentPolicyViolationError)):
        kind, retryable = BadResponseError, False
    elif isinstance(exc, (litellm.BadRequestError, litellm.NotFoundError, litellm.UnprocessableEntityError)):
        kind, retryable = ProviderError, False
    elif _caused_by_bad_json(exc):
        kind, retryable = BadResponseError, True
    elif isinstance(
        exc,
        (
            litellm.APIConnectionError,
            litellm.InternalServerError,
            litellm.ServiceUnavailableError,
            litellm.BadGatewayError,
        ),
    ):
        kind, retryable = ProviderUnavailable, True
    elif isinstance(exc, litellm.APIError):
        status = int(getattr(exc, "status_code", 0) or 0)
        kind, retryable = ProviderUnavailable, status >= 500 or status == 0
    else:
        kind, retryable = ProviderError, False
    error = kind(message, provider=provider, model=model, retryable=retryable, secrets=(secret,))
    error.retry_after_s = retry_after_seconds(exc)  # type: ignore[attr-defined]
    return error
