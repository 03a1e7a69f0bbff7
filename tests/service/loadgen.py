"""Load on the replanning service: N client threads x M replans each, and what came back.

Each thread has its own ``ReplanClient`` whose transport notes every HTTP
answer (so 429s and their ``Retry-After`` are seen even when the client
retries them). ``LoadReport`` gives throughput and latency percentiles of the
replans that succeeded; ``peak_in_flight`` says how many model calls the fake
VLM held at once. ``tests/service/test_load.py`` and
``benchmarks/serve_load.py`` share it.
"""

from __future__ import annotations

import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Sequence

import httpx

from lera_flow.client import ReplanClient

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
INSTRUCTION = "put the cyan block in the red bowl"


class NotingTransport(httpx.HTTPTransport):
    """An HTTP transport that notes each answer's status and ``Retry-After``."""

    def __init__(self, notes: list[tuple[int, str | None]], lock: threading.Lock) -> None:
        super().__init__()
        self._notes = notes
        self._lock = lock

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        response = super().handle_request(request)
        with self._lock:
            self._notes.append((response.status_code, response.headers.get("retry-after")))
        return response


@dataclass
class LoadReport:
    clients: int
    requests: int
    latencies_s: list[float] = field(default_factory=list)
    """End to end (retries included) of each replan that succeeded."""
    failures: Counter[str] = field(default_factory=Counter)
    """Exception class name -> count, for replans that raised."""
    answers: Counter[int] = field(default_factory=Counter)
    """HTTP status -> count over every attempt."""
    retry_after: list[str | None] = field(default_factory=list)
    """``Retry-After`` of every 429 answer."""
    wall_s: float = 0.0

    @property
    def ok(self) -> int:
        return len(self.latencies_s)

    @property
    def throughput(self) -> float:
        return self.ok / self.wall_s if self.wall_s else 0.0

    def percentile(self, q: float) -> float:
        values = sorted(self.latencies_s)
        if not values:
            return float("nan")
        return values[min(len(values) - 1, max(0, round(q / 100 * len(values)) - 1))]

    def line(self, label: str) -> str:
        busy = self.answers.get(429, 0)
        with_header = sum(1 for v in self.retry_after if v)
        failed = sum(self.failures.values())
        return (f"{label}: {self.clients} clients x {self.requests // max(1, self.clients)} = {self.requests} "
                f"replans; ok {self.ok}, failed {failed} {dict(self.failures) or ''}; 429 answers {busy} "
                f"({with_header} with Retry-After); throughput {self.throughput:.1f}/s; "
                f"p50 {self.percentile(50):.3f} s, p99 {self.percentile(99):.3f} s; wall {self.wall_s:.1f} s")


def run_load(
    url: str,
    *,
    token: str | None,
    clients: int,
    requests_each: int,
    body: dict[str, Any],
    retries: int,
    until_refused: bool = False,
    timeout_s: float = 120.0,
) -> LoadReport:
    """``clients`` threads each make ``requests_each`` replans; with ``until_refused`` a thread
    stops at its first failed replan (a server shutting down)."""
    report = LoadReport(clients=clients, requests=0)
    lock = threading.Lock()
    notes: list[tuple[int, str | None]] = []
    barrier = threading.Barrier(clients)

    def one_client() -> None:
        transport = NotingTransport(notes, lock)
        with ReplanClient(url, token=token, retries=retries, timeout_s=timeout_s, transport=transport) as client:
            barrier.wait()
            for _ in range(requests_each):
                started = time.perf_counter()
                try:
                    client.replan(**body)
                except Exception as exc:  # noqa: BLE001 - every outcome is counted
                    with lock:
                        report.requests += 1
                        report.failures[type(exc).__name__] += 1
                    if until_refused:
                        return
                    continue
                with lock:
                    report.requests += 1
                    report.latencies_s.append(time.perf_counter() - started)

    threads = [threading.Thread(target=one_client, daemon=True) for _ in range(clients)]
    started = time.perf_counter()
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    report.wall_s = time.perf_counter() - started
    for status, retry_after in notes:
        report.answers[status] += 1
        if status == 429:
            report.retry_after.append(retry_after)
    return report


def peak_in_flight(arrivals: Sequence[float], hold_s: float) -> int:
    """Most calls held at once, each held ``hold_s`` from its arrival (a sweep over sorted times)."""
    times = sorted(arrivals)
    peak, first = 0, 0
    for last, at in enumerate(times):
        while times[first] <= at - hold_s:
            first += 1
        peak = max(peak, last - first + 1)
    return peak


def replan_body(frame: bytes, pipeline: str = "baseline") -> dict[str, Any]:
    return {"instruction": INSTRUCTION, "plan": PLAN, "failed_action": 4, "images": [frame],
            "pipeline": pipeline}
