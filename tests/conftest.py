"""Shared pytest fixtures: the loopback fake OpenAI server and the network guard.

The autouse ``_loopback_only`` guard makes every test fail that tries to
connect (or resolve a name) anywhere but 127.0.0.1 / localhost / ::1, so no
test can reach a real provider. The autouse ``_default_cache_per_test`` gives each
test a default response cache of its own. ``fake_openai`` starts a fresh
``tests.fakeserver.FakeOpenAIServer`` per test.
"""

from __future__ import annotations

import itertools
import socket
import sys
from pathlib import Path
from typing import Any, Iterator

import pytest

_ROOT = str(Path(__file__).resolve().parent.parent)
if _ROOT not in sys.path:  # `pytest` (not `python -m pytest`) from anywhere
    sys.path.insert(0, _ROOT)

from tests.fakeserver import FakeOpenAIServer  # noqa: E402

LOOPBACK = {"127.0.0.1", "localhost", "::1", "0:0:0:0:0:0:0:1"}


class ExternalNetworkRefused(RuntimeError):
    """A test tried to reach a host other than the loopback interface."""


def _host_of(address: Any) -> str | None:
    if isinstance(address, tuple) and address:
        return str(address[0])
    return None  # AF_UNIX paths and the like are local by nature


@pytest.fixture(autouse=True)
def _loopback_only(monkeypatch: pytest.MonkeyPatch) -> None:
    real_connect = socket.socket.connect
    real_connect_ex = socket.socket.connect_ex
    real_getaddrinfo = socket.getaddrinfo

    def check(address: Any) -> None:
        host = _host_of(address)
        if host is not None and host not in LOOPBACK:
            raise ExternalNetworkRefused(f"tests may only connect to the loopback interface, not {host!r}")

    def connect(self: socket.socket, address: Any) -> Any:
        check(address)
        return real_connect(self, address)

    def connect_ex(self: socket.socket, address: Any) -> Any:
        check(address)
        return real_connect_ex(self, address)

    def getaddrinfo(host: Any, *args: Any, **kwargs: Any) -> Any:
        name = host.decode() if isinstance(host, bytes) else host
        if name is not None and str(name) not in LOOPBACK:
            raise ExternalNetworkRefused(f"tests may not resolve {name!r}")
        return real_getaddrinfo(host, *args, **kwargs)

    monkeypatch.setattr(socket.socket, "connect", connect)
    monkeypatch.setattr(socket.socket, "connect_ex", connect_ex)
    monkeypatch.setattr(socket, "getaddrinfo", getaddrinfo)


@pytest.fixture(scope="session")
def _cache_folders(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    yield tmp_path_factory.mktemp("default-caches")


@pytest.fixture(autouse=True)
def _default_cache_per_test(_cache_folders: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The default response cache (``record`` into ``.lera_cache``, as for a user) is a folder of
    each test's own: no test writes the checkout's cache or answers from another test's."""
    monkeypatch.setenv("LERA_FLOW_CACHE_DIR", str(_cache_folders / f"{next(_TESTS)}"))
    monkeypatch.delenv("LERA_FLOW_CACHE", raising=False)


_TESTS = itertools.count()


@pytest.fixture
def fake_openai() -> Iterator[FakeOpenAIServer]:
    """A started fake OpenAI-compatible server; ``.url`` is the api_base."""
    server = FakeOpenAIServer().start()
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture(autouse=True)
def _fake_environment_entry(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """Make the test-only ``fake`` environment (``tests.agent.fake_env``) known by name,
    as an installed third-party environment would be."""
    from lera_flow import envs

    monkeypatch.setitem(envs.BUILTIN_ENVIRONMENTS, "fake", "tests.agent.fake_env:ENTRY")
    envs.environment_targets.cache_clear()
    envs.get_entry.cache_clear()
    yield
    envs.environment_targets.cache_clear()
    envs.get_entry.cache_clear()
