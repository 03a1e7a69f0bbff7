"""The autouse guard in conftest.py: loopback is allowed, every other host is refused."""

from __future__ import annotations

import socket

import pytest

from tests.fakeserver import FakeOpenAIServer

# conftest is imported by pytest under its own module name; match the guard's error by message.
REFUSED = "loopback interface|may not resolve"


def test_other_hosts_are_refused() -> None:
    with socket.socket() as sock, pytest.raises(RuntimeError, match=REFUSED):
        sock.connect(("192.0.2.1", 443))  # TEST-NET-1, never routed
    with pytest.raises(RuntimeError, match=REFUSED):
        socket.create_connection(("192.0.2.1", 443), timeout=0.1)
    with pytest.raises(RuntimeError, match=REFUSED):
        socket.getaddrinfo("api.openai.com", 443)


def test_loopback_is_allowed(fake_openai: FakeOpenAIServer) -> None:
    with socket.create_connection(("127.0.0.1", fake_openai.port), timeout=1.0):
        pass
