"""Turn litellm's exceptions into lera-flow's ``ProviderError`` subclasses.

Each mapped error names the provider and model, says whether a retry may help
and carries ``retry_after_s`` when the server asked for a delay (``Retry-After``
headers, Gemini's ``retryDelay``); a quota or billing error is never retryable. Messages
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
    QuotaExceeded,
    RateLimitError,
)

_URL_QUERY = re.compile(r"(\w+://[^\s?`'\"]+)\?[^\s`'\"]*")


def scrub(text: str, secret: str | None = None) -> str:
    """One line of ``text`` without ``secret``, other secrets, URL credentials or queries."""
    line = text.strip().splitlines()[0] if text.strip() else ""
    line = redact(line, (secret,))
    line = _URL_QUERY.sub(r"\1", line)
    return line[:300]


_RETRY_DELAY = re.compile(r'"retryDelay"\s*:\s*"(\d+(?:\.\d+)?)s"')
_QUOTA = re.compile(r"insufficient_quota|billing_hard_limit|credit balance is too low", re.I)
_QUOTA_WORDS = re.compile(r"quota|billing", re.I)


def retry_after_seconds(exc: BaseException) -> float | None:
    """Seconds the server asked to wait: ``retry-after-ms``/``Retry-After`` headers, else
    the ``RetryInfo.retryDelay`` that Gemini puts in its error body; None when neither."""
    return _header_delay(exc) if _header_delay(exc) is not None else _body_delay(exc)


def _body_delay(exc: BaseException) -> float | None:
    response = getattr(exc, "response", None)
    texts = [str(exc), str(getattr(exc, "message", "") or "")]
    try:
        texts.append(str(getattr(response, "text", "") or ""))
    except Exception:  # noqa: BLE001 - a streamed or closed response has no text
        pass
    for text in texts:
        match = _RETRY_DELAY.search(text)
        if match:
            return float(match.group(1))
    return None


def is_quota_error(exc: BaseException) -> bool:
    """A quota or billing limit (OpenAI ``insufficient_quota``, Anthropic's credit balance):
    waiting does not help, so it is never retried. A quota message that comes with a
    delay (Gemini's per-minute limits say "quota" too) is a rate limit."""
    text = str(exc)
    return bool(_QUOTA.search(text)) or (bool(_QUOTA_WORDS.search(text)) and retry_after_seconds(exc) is None)


def _header_delay(exc: BaseException) -> float | None:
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
    exc: BaseException, *, provider: str, model: str, secret: str | None = None, url: str | None = None
) -> ProviderError:
    """The ``ProviderError`` for an exception raised by ``litellm.completion``; a 404
    names ``url``, the URL that was built."""
    import litellm

    message = scrub(str(exc), secret) or type(exc).__name__
    kind: type[ProviderError]
    retryable: bool
    if isinstance(exc, litellm.NotFoundError) and url:
        message = f"{message} (404 at {scrub(url)}: check --api-base; `lera-flow providers` lists the forms)"
    quota_status = (litellm.RateLimitError, litellm.BadRequestError, litellm.PermissionDeniedError)
    if isinstance(exc, quota_status) and is_quota_error(exc):
        kind, retryable = QuotaExceeded, False
        message = f"quota or billing limit reached; add credit or raise the limit, then --resume ({message})"
    elif isinstance(exc, (litellm.AuthenticationError, litellm.PermissionDeniedError)) or _missing_key(exc):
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
