"""The remote client against a hostile environment server: ``timeout_s`` bounds the whole call,
answers have a size limit, session ids and schema names are checked, and a session is released
on every ending. Each failure is a one-line ``RemoteEnvError`` (the episode ends in env_error)."""

from __future__ import annotations

import threading
import time

import pytest

from lera_flow.action_schemas.plan import Action
from lera_flow.envs.remote.env import MAX_ANSWER_BYTES, RemoteEnv
from lera_flow.envs.remote.options import RemoteOptions
from lera_flow.envs.remote.protocol import EnvInfo
from lera_flow.envs.remote.server import create_env_app
from lera_flow.errors import RemoteEnvError
from tests.agent.fake_env import FakeEnv
from tests.envs.remote.hostile import HostileEnvServer
from tests.servers import ThreadedServer


def remote(url: str, **options: object) -> RemoteEnv:
    return RemoteEnv(RemoteOptions(url=url, connect_retries=0, **options))  # type: ignore[arg-type]


def test_a_dripping_answer_ends_at_the_call_timeout_and_the_session_is_deleted() -> None:
    with HostileEnvServer(behaviour="drip") as server:
        env = remote(server.url, timeout_s=1)
        started = time.monotonic()
        with pytest.raises(RemoteEnvError, match=r"no answer within 1 s \(--env-opt timeout_s\)"):
            env.reset(1, 0)
        assert time.monotonic() - started < 5  # the whole answer drips for more than 60 s
        assert server.deleted == ["s1"]
        env.close()


def test_an_endless_answer_is_refused_at_the_size_limit() -> None:
    with HostileEnvServer(behaviour="endless") as server:
        env = remote(server.url, timeout_s=60)
        with pytest.raises(RemoteEnvError, match=f"over {MAX_ANSWER_BYTES:,} bytes"):
            env.reset(1, 0)
        assert server.deleted == ["s1"]


def test_an_answer_that_declares_10_gb_is_refused_at_once() -> None:
    with HostileEnvServer(behaviour="huge") as server:
        with pytest.raises(RemoteEnvError, match="declares 10,737,418,240 bytes"):
            remote(server.url, timeout_s=60).reset(1, 0)


@pytest.mark.parametrize("session", ["x" * 200_000, "abc\r\nX-Injected: 1", "../../v1/env", ""])
def test_a_bad_session_id_is_a_remote_env_error(session: str) -> None:
    with HostileEnvServer(session=session) as server:
        with pytest.raises(RemoteEnvError, match="not a valid SessionCreated") as err:
            remote(server.url).reset(1, 0)
    assert len(str(err.value)) < 500


@pytest.mark.parametrize("schema", ["/etc/passwd", "../secrets/keys.yaml", "C:\\keys.yaml", "tabletop.yaml"])
def test_a_server_cannot_name_a_file_of_the_client_as_its_action_schema(schema: str) -> None:
    with HostileEnvServer(action_schema=schema) as server:
        with pytest.raises(RemoteEnvError, match=r"not a valid EnvInfo \(action_schema"):
            remote(server.url).info()


class SlowEnv(FakeEnv):
    """``pick('gray block')`` takes until ``release`` is set."""

    release = threading.Event()

    def execute(self, action: Action) -> object:  # type: ignore[override]
        if action == Action.of("pick", "gray block"):
            self.release.wait(10)
        return super().execute(action)


def test_a_timed_out_session_is_released_at_once_so_the_next_client_gets_one() -> None:
    info = EnvInfo(name="slow", action_schema="tabletop")
    with ThreadedServer(create_env_app(SlowEnv, info, max_sessions=1)) as server:
        first = remote(server.url, timeout_s=0.5)
        first.reset(1, 0)
        with pytest.raises(RemoteEnvError, match="no answer within 0.5 s"):
            first.execute(Action.of("pick", "gray block"))  # the server is still in that call
        second = remote(server.url)
        try:
            assert second.reset(2, 0).task_id == 2  # the only session slot was given back
        finally:
            SlowEnv.release.set()
            second.close()
            first.close()
        assert len(server.app.state.sessions) == 0
