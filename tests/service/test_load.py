"""The service under load (small in-suite versions of ``benchmarks/serve_load.py``).

Against the fake VLM with latency L: at most the limit of calls are in flight;
below the limit nothing is lost or refused; above it the extra calls get 429
with ``Retry-After`` and, retried by the client, all succeed; a request over
the request timeout gets 504; SIGTERM during load leaves no request without
an answer and the server exits 0.
"""

from __future__ import annotations

import json
import signal
import threading
import time
from pathlib import Path
from typing import Iterator

import httpx
import pytest

from lera_flow.client import ReplanClient
from lera_flow.errors import RequestTimeout
from tests.fakeserver import FakeOpenAIServer, FakeReply, ReceivedRequest
from tests.servers import ROOT, ServerProcess
from tests.service.loadgen import INSTRUCTION, PLAN, peak_in_flight, replan_body, run_load

TOKEN = "load-test-token-0123456789"
LATENCY_S = 0.2
LIMIT = 6
FRAME = (ROOT / "docs" / "frames" / "tabletop_after_drop.png").read_bytes()
HANG = "please hang"


def answer(request: ReceivedRequest) -> FakeReply:
    if HANG in request.all_text():
        return FakeReply.hang(2.5)
    return FakeReply.of(f"[{PLAN}]", delay_s=LATENCY_S)


@pytest.fixture(scope="module")
def vlm() -> Iterator[FakeOpenAIServer]:
    with FakeOpenAIServer(answer) as server:
        yield server


def start_service(vlm: FakeOpenAIServer, tmp: Path, limit: int, *extra: str) -> ServerProcess:
    server = ServerProcess(
        "serve", "--model", "openai/fake-vlm", "--api-base", vlm.url, "--cache-mode", "off", "--retries", "0",
        "--max-concurrency", str(limit), "--trace", str(tmp / "trace.jsonl"), *extra,
        env={"LERA_FLOW_TOKEN": TOKEN, "OPENAI_API_KEY": "sk-load-test-key"},
    ).start()
    try:
        with ReplanClient(server.url, token=TOKEN, retries=30) as warm:  # the first call waits for litellm
            for attempt in range(10):
                try:
                    warm.replan(**replan_body(FRAME))
                    break
                except RequestTimeout:
                    if attempt == 9:
                        raise
    except BaseException:
        server.kill()  # no server outlives a failed start
        raise
    return server


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("load")


@pytest.fixture(scope="module")
def service(vlm: FakeOpenAIServer, workdir: Path) -> Iterator[ServerProcess]:
    server = start_service(vlm, workdir, LIMIT, "--request-timeout", "1")
    yield server
    assert server.stop() == 0, server.stderr  # (the SIGTERM test may have stopped it already: 0 too)


def test_below_the_limit_nothing_is_lost_or_refused(service: ServerProcess, vlm: FakeOpenAIServer) -> None:
    before = len(vlm.chat_requests)
    report = run_load(service.url, token=TOKEN, clients=LIMIT, requests_each=6, body=replan_body(FRAME),
                      retries=0)
    print("\n" + report.line(f"below the limit ({LIMIT} in flight, L = {LATENCY_S} s)"))
    assert report.ok == report.requests == LIMIT * 6
    assert not report.failures and set(report.answers) == {200}
    arrivals = [r.at for r in vlm.chat_requests[before:]]
    assert len(arrivals) == LIMIT * 6 and peak_in_flight(arrivals, 0.95 * LATENCY_S) <= LIMIT


def test_above_the_limit_the_extra_calls_get_429_with_retry_after(
    service: ServerProcess, vlm: FakeOpenAIServer
) -> None:
    before = len(vlm.chat_requests)
    refused = run_load(service.url, token=TOKEN, clients=4 * LIMIT, requests_each=2, body=replan_body(FRAME),
                       retries=0)
    print("\n" + refused.line(f"above the limit, no retries ({LIMIT} in flight)"))
    assert set(refused.answers) == {200, 429}
    assert refused.failures["ServiceBusy"] == refused.answers[429] > 0
    assert all(value is not None and int(value) >= 1 for value in refused.retry_after)
    retried = run_load(service.url, token=TOKEN, clients=4 * LIMIT, requests_each=2, body=replan_body(FRAME),
                       retries=30)
    print(retried.line(f"above the limit, the client retries after Retry-After ({LIMIT} in flight)"))
    assert retried.ok == retried.requests == 4 * LIMIT * 2 and not retried.failures
    assert retried.answers[429] > 0
    arrivals = [r.at for r in vlm.chat_requests[before:]]
    assert peak_in_flight(arrivals, 0.95 * LATENCY_S) <= LIMIT


def test_a_replan_over_the_request_timeout_is_504_and_its_slot_comes_back(service: ServerProcess) -> None:
    with ReplanClient(service.url, token=TOKEN, retries=0) as client:
        with pytest.raises(RequestTimeout, match="no new plan within 1 s") as info:
            client.replan(instruction=HANG, plan=PLAN, failed_action=4, images=[FRAME], pipeline="baseline")
        assert info.value.status == 504  # type: ignore[attr-defined]
        deadline = time.monotonic() + 30  # the hung call ends with the fake server's hang
        while httpx.get(f"{service.url}/v1/health", timeout=5).json()["in_flight"] and time.monotonic() < deadline:
            time.sleep(0.1)
        assert httpx.get(f"{service.url}/v1/health", timeout=5).json()["in_flight"] == 0
        assert client.replan(instruction=INSTRUCTION, plan=PLAN, failed_action=4, images=[FRAME],
                             pipeline="baseline").plan.startswith("[locate")


def test_sigterm_during_load_leaves_no_request_without_an_answer(service: ServerProcess, workdir: Path) -> None:
    """Last in this module: it stops the module's server."""
    trace = workdir / "trace.jsonl"
    served_before = served(trace)

    def terminate() -> None:
        time.sleep(1.0)
        service.proc.send_signal(signal.SIGTERM)  # type: ignore[union-attr]

    killer = threading.Thread(target=terminate)
    killer.start()
    try:  # each client replans until it is refused (429s are retried: only the shutdown refuses)
        report = run_load(service.url, token=TOKEN, clients=LIMIT + 2, requests_each=1000,
                          body=replan_body(FRAME), retries=30, until_refused=True)
    finally:
        killer.join()
        code = service.wait()
    print("\n" + report.line(f"SIGTERM during load ({LIMIT} in flight)"))
    assert code == 0, service.stderr
    assert service.proc.poll() is not None  # the server is gone
    # every replan either got its plan or was refused with an answer (503, or no connection at all):
    # none was cut off after it was sent
    assert set(report.failures) <= {"ServiceUnavailable"}, report.failures
    assert report.answers[503] > 0 and report.failures["ServiceUnavailable"] == LIMIT + 2
    assert set(report.answers) <= {200, 429, 503}
    assert served(trace) - served_before == report.ok > 0  # every replan the server finished reached its client


def served(trace: Path) -> int:
    lines = [json.loads(line) for line in trace.read_text().splitlines()]
    return sum(1 for line in lines if line["path"] == "/v1/replan" and line["status"] == 200)
