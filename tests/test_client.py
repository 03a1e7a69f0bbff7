"""``ReplanClient`` over a mock transport: retries on 429/503 after Retry-After, errors by class name."""

from __future__ import annotations

import json
from email.utils import formatdate
import time

import httpx
import pytest

from lera_flow import client as client_module
from lera_flow.client import ReplanClient, retry_after_s
from lera_flow.errors import PlanError, ServiceBusy, ServiceError, ServiceUnavailable, UsageError

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
OK = {"request_id": "r", "pipeline": "lera", "model": "reference", "plan": f"[{PLAN}]", "actions": [],
      "stages": [], "usage": {}, "cost": None, "cache_hit": False}


def error(type_: str, status: int, **attributes: object) -> dict:
    return {"error": {"type": type_, "message": f"{type_} happened", "status": status, "attributes": attributes}}


def scripted(*answers: httpx.Response, seen: list[httpx.Request]) -> httpx.MockTransport:
    queue = list(answers)

    def handle(request: httpx.Request) -> httpx.Response:
        seen.append(request)
        return queue.pop(0)

    return httpx.MockTransport(handle)


@pytest.fixture
def sleeps(monkeypatch: pytest.MonkeyPatch) -> list[float]:
    waited: list[float] = []
    monkeypatch.setattr(client_module.time, "sleep", waited.append)
    return waited


def test_429_and_503_are_retried_after_retry_after(sleeps: list[float]) -> None:
    seen: list[httpx.Request] = []
    transport = scripted(
        httpx.Response(429, json=error("ServiceBusy", 429), headers={"Retry-After": "2"}),
        httpx.Response(503, json=error("ServiceUnavailable", 503)),
        httpx.Response(200, json=OK), seen=seen)
    with ReplanClient("http://127.0.0.1:1", token="t" * 20, transport=transport, backoff_s=0.25) as c:
        answer = c.replan(instruction="x", plan=PLAN, failed_action=4, images=[b"\x89PNG"])
    assert answer.plan == f"[{PLAN}]" and sleeps == [2.0, 0.5]  # the header, then doubling backoff
    body = json.loads(seen[0].content)
    assert body["failed_action"] == 4 and body["images"] == ["iVBORw=="] and "model" not in body
    assert seen[0].headers["authorization"] == "Bearer " + "t" * 20


def test_retries_stop_at_the_limit_and_at_a_too_long_wait(sleeps: list[float]) -> None:
    busy = httpx.Response(429, json=error("ServiceBusy", 429), headers={"Retry-After": "1"})
    with ReplanClient("http://127.0.0.1:1", retries=2, transport=scripted(busy, busy, busy, seen=[])) as c:
        with pytest.raises(ServiceBusy, match="ServiceBusy happened"):
            c.pipelines()
    assert sleeps == [1.0, 1.0]
    sleeps.clear()
    later = httpx.Response(503, json=error("ServiceUnavailable", 503), headers={"Retry-After": "600"})
    with ReplanClient("http://127.0.0.1:1", max_retry_after_s=60, transport=scripted(later, seen=[])) as c:
        with pytest.raises(ServiceUnavailable):
            c.health()
    assert sleeps == []


def test_other_errors_are_raised_as_the_library_s_class_without_retry(sleeps: list[float]) -> None:
    seen: list[httpx.Request] = []
    transport = scripted(httpx.Response(502, json=error("PlanError", 502, step=1, reason="unknown action")),
                         httpx.Response(422, json=error("UsageError", 422)),
                         httpx.Response(500, text="<html>proxy error</html>"), seen=seen)
    with ReplanClient("http://127.0.0.1:1", transport=transport) as c:
        with pytest.raises(PlanError) as info:
            c.replan(instruction="x", plan=PLAN)
        assert info.value.step == 1 and info.value.status == 502  # type: ignore[attr-defined]
        with pytest.raises(UsageError):
            c.replan(instruction="x", plan=PLAN)
        with pytest.raises(ServiceError, match="answered 500 without an error body"):
            c.replan(instruction="x", plan=PLAN)
    assert len(seen) == 3 and sleeps == []


def test_a_connection_that_breaks_mid_call_is_not_retried(sleeps: list[float]) -> None:
    def broken(request: httpx.Request) -> httpx.Response:
        raise httpx.ReadError("connection reset", request=request)

    with ReplanClient("http://127.0.0.1:1", transport=httpx.MockTransport(broken)) as c:
        with pytest.raises(ServiceError, match="the replan may have run"):
            c.replan(instruction="x", plan=PLAN)
    assert sleeps == []


def test_retry_after_reads_seconds_and_http_dates() -> None:
    assert retry_after_s("3") == 3.0
    assert retry_after_s(None) is None and retry_after_s("soon") is None
    in_a_minute = retry_after_s(formatdate(time.time() + 60, usegmt=True))
    assert in_a_minute is not None and 55 <= in_a_minute <= 61
