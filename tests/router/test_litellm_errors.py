"""Error mapping helpers: Retry-After parsing and message scrubbing."""

from __future__ import annotations

from email.utils import format_datetime
from datetime import datetime, timedelta, timezone

import httpx

from lera_flow.router.litellm_errors import retry_after_seconds, scrub


class _WithResponse(Exception):
    def __init__(self, headers: dict[str, str]) -> None:
        super().__init__("x")
        self.response = httpx.Response(429, headers=headers)


def test_retry_after_forms() -> None:
    assert retry_after_seconds(_WithResponse({"Retry-After": "3"})) == 3.0
    assert retry_after_seconds(_WithResponse({"retry-after-ms": "250"})) == 0.25
    later = format_datetime(datetime.now(timezone.utc) + timedelta(seconds=30), usegmt=True)
    assert 25 <= (retry_after_seconds(_WithResponse({"Retry-After": later})) or 0) <= 31
    assert retry_after_seconds(_WithResponse({})) is None
    assert retry_after_seconds(ValueError("no response")) is None


def test_scrub_removes_secrets_and_url_credentials() -> None:
    text = "failed: key sk-abc at http://user:pw@host/v1?token=t1 more\nsecond line sk-abc"
    clean = scrub(text, "sk-abc")
    assert "sk-abc" not in clean and "pw" not in clean and "t1" not in clean and "second" not in clean
    assert "http://host/v1" in clean
