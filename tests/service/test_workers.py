"""``lera-flow serve --workers 2``: two processes on one port share the limit of calls in flight and the budget."""

from __future__ import annotations

from pathlib import Path
from typing import Iterator

import pytest

from lera_flow.client import ReplanClient
from lera_flow.errors import BudgetExceeded
from tests.evaluation.processes import descendants, wait_gone
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.servers import ROOT, ServerProcess
from tests.service.loadgen import PLAN, peak_in_flight, replan_body, run_load

TOKEN = "workers-test-token-0123456789"
LATENCY_S = 0.3
LIMIT = 3
FRAME = (ROOT / "docs" / "frames" / "tabletop_after_drop.png").read_bytes()


@pytest.fixture(scope="module")
def vlm() -> Iterator[FakeOpenAIServer]:
    with FakeOpenAIServer(FakeReply.of(f"[{PLAN}]", delay_s=LATENCY_S)) as server:
        yield server


def start(vlm: FakeOpenAIServer, tmp: Path, *extra: str) -> ServerProcess:
    return ServerProcess(
        "serve", "--workers", "2", "--model", "openai/fake-vlm", "--api-base", vlm.url, "--cache-mode", "off",
        "--retries", "0", "--trace", str(tmp / "trace.jsonl"), *extra,
        env={"LERA_FLOW_TOKEN": TOKEN, "OPENAI_API_KEY": "sk-workers-test-key"},
    ).start()


def test_two_processes_hold_one_limit_of_calls_in_flight(vlm: FakeOpenAIServer, tmp_path: Path) -> None:
    server = start(vlm, tmp_path, "--max-concurrency", str(LIMIT))
    try:
        assert len(descendants(server.pid)) >= 2
        run_load(server.url, token=TOKEN, clients=2, requests_each=2, body=replan_body(FRAME), retries=50)  # warm
        before = len(vlm.chat_requests)
        report = run_load(server.url, token=TOKEN, clients=4 * LIMIT, requests_each=3, body=replan_body(FRAME),
                          retries=0)
        arrivals = [r.at for r in vlm.chat_requests[before:]]
    finally:
        children = descendants(server.pid)
        code = server.stop()
    assert code == 0, server.stderr
    assert not wait_gone(children, 30.0)  # SIGTERM to the parent stops every server process
    assert set(report.answers) == {200, 429}  # the extra calls are refused, whichever process they reach
    assert report.ok > 0 and peak_in_flight(arrivals, 0.95 * LATENCY_S) <= LIMIT


REQUESTS = 12
"""Each on a new connection, which the kernel hands to either process: one budget of 2 calls,
not 2 per process (all 12 reaching one process has a chance of 1 in 2**11)."""


def test_two_processes_spend_one_budget(vlm: FakeOpenAIServer, tmp_path: Path) -> None:
    server = start(vlm, tmp_path, "--max-calls", "2")
    before = len(vlm.chat_requests)
    refused = 0
    try:
        for _ in range(REQUESTS):
            with ReplanClient(server.url, token=TOKEN, retries=0) as client:  # a new connection each time
                try:
                    client.replan(**replan_body(FRAME))
                except BudgetExceeded:
                    refused += 1
    finally:
        assert server.stop() == 0, server.stderr
    assert len(vlm.chat_requests) - before == 2
    assert refused == REQUESTS - 2
