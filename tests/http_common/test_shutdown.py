"""SIGTERM with a model call in flight: the server exits within ``--shutdown-timeout`` (plus a
moment), a second signal stops it at once, and neither prints an asyncio traceback."""

from __future__ import annotations

import signal
import threading
import time
from typing import Iterator

import httpx
import pytest

from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.servers import ServerProcess

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
BODY = {"instruction": "put the cyan block in the red bowl", "plan": PLAN, "failed_action": 4, "pipeline": "ra"}


@pytest.fixture
def hanging_model() -> Iterator[FakeOpenAIServer]:
    with FakeOpenAIServer(FakeReply.hang(60)) as server:
        yield server


def serve_with_a_call_in_flight(model: FakeOpenAIServer, tmp_path) -> ServerProcess:  # type: ignore[no-untyped-def]
    server = ServerProcess("serve", "--model", "openai/fake-vlm", "--api-base", model.url, "--retries", "0",
                           "--timeout", "60", "--cache-mode", "off", "--shutdown-timeout", "2",
                           "--trace", str(tmp_path / "trace.jsonl"), env={"OPENAI_API_KEY": "sk-loopback"}).start()
    threading.Thread(target=lambda: httpx.post(server.url + "/v1/replan", json=BODY, timeout=90), daemon=True).start()
    deadline = time.monotonic() + 60
    while not model.chat_requests and time.monotonic() < deadline:  # the call is in flight at the model
        time.sleep(0.05)
    assert model.chat_requests
    return server


def test_sigterm_with_a_call_in_flight_honours_the_shutdown_timeout(hanging_model, tmp_path) -> None:  # type: ignore[no-untyped-def]
    server = serve_with_a_call_in_flight(hanging_model, tmp_path)
    started = time.monotonic()
    code = server.stop(signal.SIGTERM, timeout_s=30)
    took = time.monotonic() - started
    assert took < 8, server.stderr  # 2 s of drain, then it stops (the call would hang for 60 s)
    assert code == 0 and "calls still in flight after 2 s" in server.stderr
    assert "Traceback" not in server.stderr, server.stderr


def test_a_second_sigterm_stops_at_once(hanging_model, tmp_path) -> None:  # type: ignore[no-untyped-def]
    server = serve_with_a_call_in_flight(hanging_model, tmp_path)
    assert server.proc is not None
    server.proc.send_signal(signal.SIGTERM)
    time.sleep(0.5)
    started = time.monotonic()
    server.stop(signal.SIGTERM, timeout_s=30)
    assert time.monotonic() - started < 4, server.stderr
    assert "Traceback" not in server.stderr, server.stderr
