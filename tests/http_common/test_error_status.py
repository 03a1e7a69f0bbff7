"""HTTP statuses and error bodies for the library's exceptions; no secret in a body."""

from __future__ import annotations

import pytest

from lera_flow.errors import (
    BudgetExceeded, CacheMiss, ImageError, NoAnswer, PipelineError, PlanError, ProviderTimeout, ProviderUnavailable,
    RequestTimeout, ServiceBusy, UsageError, error_from_name,
)
from lera_flow.http_common.error_status import error_body, http_status, retry_after_header


@pytest.mark.parametrize("exc, status", [
    (ImageError("bad"), 422),
    (UsageError("bad"), 422),
    (PipelineError("broken file"), 500),
    (PlanError("no plan", step=1), 502),
    (NoAnswer("refusal", detail="stop_reason: refusal", stage="look", model="anthropic/claude-x"), 502),
    (ProviderUnavailable("down", provider="openai", model="m", retryable=True), 502),
    (ProviderTimeout("slow", provider="openai", model="m"), 504),
    (BudgetExceeded("spent", provider="openai", model="m"), 402),
    (CacheMiss(stage="look", key="k"), 409),
    (ServiceBusy("full", retry_after_s=1.0), 429),
    (RequestTimeout("late"), 504),
    (KeyError("a bug"), 500),
])
def test_each_kind_of_error_has_its_status(exc: BaseException, status: int) -> None:
    assert http_status(exc) == status
    assert error_body(exc, request_id="r1").error.status == status


def test_a_body_names_the_class_and_carries_its_fields_and_rebuilds_the_exception() -> None:
    body = error_body(PlanError("unknown action 'fly'", step=2), request_id="r1").error
    assert body.type == "PlanError" and body.attributes["step"] == 2 and body.request_id == "r1"
    again = error_from_name(body.type, body.message, body.attributes)
    assert isinstance(again, PlanError) and str(again) == "invalid plan: step 3: unknown action 'fly'"
    assert again.step == 2  # type: ignore[attr-defined]


def test_a_body_never_shows_the_token_or_a_bug_s_internals() -> None:
    secret = "the-service-token-0123456789"
    body = error_body(UsageError(f"header was {secret}"), request_id=None, secrets=(secret,)).error
    assert secret not in body.message and "***" in body.message
    bug = error_body(RuntimeError(f"internal detail {secret}"), request_id="r9").error
    assert bug.type == "ServiceError" and "internal detail" not in bug.message and "r9" in bug.message


def test_retry_after_is_whole_seconds_at_least_one() -> None:
    assert retry_after_header(0.2) == [("retry-after", "1")]
    assert retry_after_header(2.1) == [("retry-after", "3")]
    assert retry_after_header(None) == []


def test_a_refusal_crosses_the_wire_as_itself() -> None:
    body = error_body(NoAnswer("blocked", detail="finishReason: SAFETY", stage="look", model="gemini/x"),
                      request_id="r2").error
    again = error_from_name(body.type, body.message, body.attributes)
    assert isinstance(again, NoAnswer) and again.outcome == "blocked" and "finishReason: SAFETY" in str(again)
