"""The service under slow and vanishing clients: a stalled upload takes no slot (the body is read,
within its own timeout, before admission), and a client gone mid-body costs one log line."""

from __future__ import annotations

import socket
import time
from pathlib import Path
from typing import Iterator

import httpx
import pytest

from tests.servers import ServerProcess, ThreadedServer

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
BODY = {"instruction": "put the cyan block in the red bowl", "plan": PLAN, "failed_action": 4,
        "hints": {"plan": PLAN, "failure": "the cyan block was dropped"}, "pipeline": "ra"}


def stalled_upload(url: str, declared: int = 100_000) -> socket.socket:
    """A socket that sends the headers of a ``declared``-byte body and its first 15 bytes, then waits."""
    host, port = url.removeprefix("http://").split(":")
    sock = socket.create_connection((host, int(port)))
    sock.sendall(f"POST /v1/replan HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n"
                 f"Content-Length: {declared}\r\n\r\n".encode() + b'{"instruction":')
    return sock


@pytest.fixture(scope="module")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerProcess]:
    with ServerProcess("serve", "--model", "reference", "--max-in-flight", "2", "--cache-mode", "off",
                       "--trace", str(tmp_path_factory.mktemp("slow") / "trace.jsonl")) as server:
        yield server


def test_two_stalled_uploads_lock_no_robot_out(service: ServerProcess) -> None:
    stalled = [stalled_upload(service.url) for _ in range(2)]
    try:
        time.sleep(0.3)  # both are inside the route, waiting for their bodies
        answers = [httpx.post(service.url + "/v1/replan", json=BODY, timeout=30) for _ in range(3)]
        assert [a.status_code for a in answers] == [200, 200, 200], answers[-1].text
        assert httpx.get(service.url + "/v1/health", timeout=5).json()["in_flight"] == 0
    finally:
        for sock in stalled:
            sock.close()  # gone mid-body


def test_a_client_gone_mid_body_is_one_log_line(service: ServerProcess) -> None:
    sock = stalled_upload(service.url)
    time.sleep(0.3)
    sock.close()
    time.sleep(0.5)
    assert service.stop() == 0
    assert "went away before its body arrived" in service.stderr
    assert "Traceback" not in service.stderr and "ClientDisconnect" not in service.stderr, service.stderr


def test_a_body_that_does_not_arrive_in_time_is_408(tmp_path: Path) -> None:
    from lera_flow.service.app import create_app
    from lera_flow.service.settings import ServiceSettings

    settings = ServiceSettings(max_in_flight=1, body_timeout_s=0.5, trace_path=None)
    with ThreadedServer(create_app(settings)) as server:
        sock = stalled_upload(server.url)
        try:
            sock.settimeout(10)
            started = time.monotonic()
            head = sock.recv(65536).decode()
            while "\r\n\r\n" in head and "did not arrive" not in head and time.monotonic() - started < 5:
                more = sock.recv(65536).decode()  # the body may come in a second segment
                if not more:
                    break
                head += more
            assert time.monotonic() - started < 5
        finally:
            sock.close()
        assert head.startswith("HTTP/1.1 408") and "did not arrive within 0.5 s" in head
        assert httpx.post(server.url + "/v1/replan", json=BODY, timeout=30).status_code == 200
