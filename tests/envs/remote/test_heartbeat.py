"""Session leases: a client renews its session from a heartbeat thread, so a slow model call
never loses it, and the server reclaims the session (and its environment) of a client killed
with ``kill -9`` within ``--session-lease`` instead of ``--session-idle-timeout`` (600 s)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import httpx
import pytest

from lera_flow.action_schemas.plan import Action
from lera_flow.cli import main
from lera_flow.envs.remote.env import RemoteEnv
from lera_flow.envs.remote.heartbeat import Heartbeat
from lera_flow.envs.remote.options import RemoteOptions
from lera_flow.envs.remote.protocol import EnvInfo
from lera_flow.envs.remote.server import create_env_app
from lera_flow.errors import UsageError
from tests.agent.fake_env import FakeEnv
from tests.envs.remote.hostile import HostileEnvServer
from tests.servers import ROOT, ServerProcess, ThreadedServer

INFO = EnvInfo(name="fake", action_schema="tabletop")
CLIENT = """
import sys, time
from lera_flow.envs.remote.env import RemoteEnv
from lera_flow.envs.remote.options import RemoteOptions
env = RemoteEnv(RemoteOptions(url=sys.argv[1], connect_retries=0))
env.reset(1, 0)
print("ready", flush=True)
time.sleep(600)  # a long model call: no environment call, only heartbeats
"""


class ClosingEnv(FakeEnv):
    closed: list[int] = []

    def close(self) -> None:
        ClosingEnv.closed.append(1)


def remote(url: str) -> RemoteEnv:
    return RemoteEnv(RemoteOptions(url=url, connect_retries=0))


def new_session(url: str) -> int:
    return httpx.post(f"{url}/v1/sessions", timeout=10).status_code


def test_a_client_killed_with_sigkill_frees_its_session_within_the_lease() -> None:
    lease_s = 2.0
    server = ServerProcess("serve-env", "tabletop", "--max-sessions", "1", "--session-lease", str(lease_s),
                           "--session-idle-timeout", "600").start(health="/v1/env")
    client = subprocess.Popen([sys.executable, "-c", CLIENT, server.url], stdout=subprocess.PIPE, text=True,
                              env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        assert client.stdout is not None and client.stdout.readline() == "ready\n"
        assert new_session(server.url) == 429  # the only session is the client's
        time.sleep(2 * lease_s)  # the client is alive and waits on its "model": it keeps the session
        assert new_session(server.url) == 429
        client.send_signal(signal.SIGKILL)
        client.wait(timeout=30)
        killed = time.monotonic()
        while new_session(server.url) != 201:  # the server reclaims it: a new client gets the slot
            assert time.monotonic() - killed < lease_s + 10, "the dead client's session was not reclaimed"
            time.sleep(0.1)
    finally:
        client.kill()
        client.wait()
        assert server.stop() == 0, server.stderr


def test_a_live_client_with_a_slow_model_call_keeps_its_session() -> None:
    ClosingEnv.closed = []
    with ThreadedServer(create_env_app(ClosingEnv, INFO, max_sessions=1, lease_s=0.5)) as server:
        env = remote(server.url)
        try:
            env.reset(1, 0)
            session = env._session
            time.sleep(2.5)  # five leases without an environment call: the heartbeat renews it
            assert env.execute(Action.of("locate", "cyan block")).success
            assert env._session == session and len(server.app.state.sessions) == 1 and ClosingEnv.closed == []
        finally:
            env.close()
        assert env._heartbeat is None and len(server.app.state.sessions) == 0 and ClosingEnv.closed == [1]
        assert httpx.post(f"{server.url}/v1/sessions/{session}/heartbeat").status_code == 404


def test_a_server_built_without_leases_says_so_and_its_clients_send_no_heartbeats() -> None:
    with ThreadedServer(create_env_app(FakeEnv, INFO, lease_s=None)) as server:
        env = remote(server.url)
        try:
            env.reset(1, 0)
            assert env.info().session_lease_s is None and env._heartbeat is None
            assert httpx.post(f"{server.url}/v1/sessions/{env._session}/heartbeat").status_code == 501
        finally:
            env.close()


def test_a_server_from_before_leases_gets_no_heartbeats() -> None:
    with HostileEnvServer() as server:  # its EnvInfo has no session_lease_s
        env = remote(server.url)
        env.reset(1, 0)
        assert env._heartbeat is None
        env.close()


def test_the_heartbeat_stops_when_the_session_is_gone() -> None:
    beats: list[int] = []
    heartbeat = Heartbeat(lambda: bool(beats.append(1)) or len(beats) < 3, lease_s=0.03)
    deadline = time.monotonic() + 30
    while heartbeat.alive and time.monotonic() < deadline:
        time.sleep(0.01)
    assert not heartbeat.alive and len(beats) == 3


def test_session_lease_flag_reaches_the_server(monkeypatch: pytest.MonkeyPatch) -> None:
    import lera_flow.envs.remote.server as server

    seen: dict[str, object] = {}

    def capture(factory: object, info: EnvInfo, **kw: object) -> None:
        seen.update(kw)
        raise UsageError("captured")

    monkeypatch.setattr(server, "create_env_app", capture)
    monkeypatch.delenv("LERA_FLOW_TOKEN", raising=False)
    assert main(["serve-env", "tabletop", "--session-lease", "7.5"]) == 2
    assert seen["lease_s"] == 7.5
    assert main(["serve-env", "tabletop", "--session-lease", "0"]) == 2
