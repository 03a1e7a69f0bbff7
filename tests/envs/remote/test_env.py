"""``RemoteEnv`` against the environment server in a real uvicorn (a thread on 127.0.0.1).

The symbolic ``FakeEnv`` served over HTTP behaves exactly like the ``FakeEnv``
itself; every way a remote call can go wrong (an error answer, a slow
environment, a server that is gone, a session it forgot, no hints, a wrong
token) is a ``RemoteEnvError`` that says what happened.
"""

from __future__ import annotations

import threading
from typing import Iterator

import pytest

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs import get_entry
from lera_flow.envs.remote.env import RemoteEnv
from lera_flow.envs.remote.options import RemoteOptions
from lera_flow.envs.remote.protocol import EnvInfo
from lera_flow.envs.remote.server import create_env_app
from lera_flow.errors import RemoteEnvError, SimulationError, UsageError
from lera_flow.http_common.shutdown import bind
from tests.agent.fake_env import FakeEnv
from tests.servers import ThreadedServer

INFO = EnvInfo(name="fake", action_schema="tabletop", runs_per_task=10, hints=True)
TOKEN = "remote-env-token-0123456789"


class BrokenEnv(FakeEnv):
    """Fails the third action it executes; hangs on ``pick('gray block')``."""

    def __init__(self) -> None:
        super().__init__()
        self.calls = 0
        self.release = threading.Event()

    def execute(self, action: Action) -> object:  # type: ignore[override]
        self.calls += 1
        if action == Action.of("pick", "gray block"):
            self.release.wait(10)
        if self.calls == 3:
            raise SimulationError("the simulator crashed")
        return super().execute(action)


@pytest.fixture
def served() -> Iterator[ThreadedServer]:
    with ThreadedServer(create_env_app(FakeEnv, INFO, max_sessions=2)) as server:
        yield server


def remote(url: str, **options: object) -> RemoteEnv:
    return RemoteEnv(RemoteOptions(url=url, connect_retries=0, **options))  # type: ignore[arg-type]


def test_a_served_fake_env_behaves_like_the_fake_env(served: ThreadedServer) -> None:
    here, there = FakeEnv(), remote(served.url)
    try:
        assert [t.task_id for t in there.tasks()] == [t.task_id for t in here.tasks()]
        assert there.info().action_schema == "tabletop" and there.info().text_observations is False
        for task_id, run in ((2, 3), (3, 1)):
            task = here.reset(task_id, run)
            assert there.reset(task_id, run) == task
            for action in task.plan:
                assert there.execute(action) == here.execute(action)
                assert there.observe(image=False) == here.observe(image=False)
            assert there.goal_status() == here.goal_status()
            seen, expected = there.observe(image=True), here.observe(image=True)
            assert seen.image is not None and seen.image.sha256 == expected.image.sha256  # type: ignore[union-attr]
            failed = Action.of("place", "red bowl")
            assert there.reference_hints(failed, Plan()) == here.reference_hints(failed, Plan())
    finally:
        there.close()


def test_an_environment_error_is_a_remote_env_error_naming_it() -> None:
    with ThreadedServer(create_env_app(BrokenEnv, INFO)) as server:
        env = remote(server.url)
        env.reset(1, 0)
        env.execute(Action.of("locate", "cyan block"))
        env.execute(Action.of("locate", "red bowl"))
        with pytest.raises(RemoteEnvError, match="500 SimulationError: the simulator crashed") as info:
            env.execute(Action.of("pick", "cyan block"))
        assert isinstance(info.value, SimulationError) and info.value.url == server.url
        with pytest.raises(RemoteEnvError, match="before reset"):
            env.execute(Action.of("done"))  # the session was given up with the episode
        env.close()


def test_a_slow_environment_ends_the_call_at_the_timeout() -> None:
    instances: list[BrokenEnv] = []

    def build() -> BrokenEnv:
        instances.append(BrokenEnv())
        return instances[-1]

    with ThreadedServer(create_env_app(build, INFO)) as server:
        env = remote(server.url, timeout_s=0.3)
        env.reset(1, 0)
        with pytest.raises(RemoteEnvError, match=r"no answer within 0.3 s \(--env-opt timeout_s\)"):
            env.execute(Action.of("pick", "gray block"))
        for made in instances:
            made.release.set()
        env.close()


def test_a_server_that_is_gone_is_a_remote_env_error() -> None:
    sock = bind("127.0.0.1", 0)
    url = f"http://127.0.0.1:{sock.getsockname()[1]}"
    sock.close()  # nothing listens there now
    env = remote(url)
    with pytest.raises(RemoteEnvError, match="cannot connect .* is the environment server"):
        env.reset(1, 0)
    env.close()


def test_a_forgotten_session_is_replaced_at_the_next_reset(served: ThreadedServer) -> None:
    env = remote(served.url)
    env.reset(1, 0)
    sessions = served.app.state.sessions
    sessions.close_all()  # what a restart of the server does to our session
    with pytest.raises(RemoteEnvError, match="404 UsageError: unknown session"):
        env.execute(Action.of("locate", "cyan block"))
    assert env.reset(2, 0).task_id == 2 and len(sessions) == 1
    assert env.execute(Action.of("locate", "blue block")).success
    env.close()
    assert len(sessions) == 0  # close ends the session on the server


def test_hints_are_refused_with_501_when_the_environment_offers_none() -> None:
    info = INFO.model_copy(update={"hints": False})
    with ThreadedServer(create_env_app(FakeEnv, info)) as server:
        env = remote(server.url)
        env.reset(1, 0)
        with pytest.raises(RemoteEnvError, match="501 ServiceError: .* gives no privileged hints"):
            env.reference_hints(None, Plan())
        env.close()


def test_a_token_is_required_when_the_server_has_one(monkeypatch: pytest.MonkeyPatch) -> None:
    with ThreadedServer(create_env_app(FakeEnv, INFO, token=TOKEN)) as server:
        monkeypatch.delenv("LERA_FLOW_TOKEN", raising=False)
        with pytest.raises(RemoteEnvError, match="401 ServiceAuthError"):
            remote(server.url).tasks()
        monkeypatch.setenv("LERA_FLOW_TOKEN", TOKEN)
        assert len(remote(server.url).tasks()) == 3


def test_sessions_are_limited_and_an_unknown_task_is_a_user_error(served: ThreadedServer) -> None:
    first, second, third = (remote(served.url) for _ in range(3))
    first.reset(1, 0)
    second.reset(1, 0)
    with pytest.raises(RemoteEnvError, match="429 ServiceBusy: all 2 sessions are in use"):
        third.reset(1, 0)
    with pytest.raises(RemoteEnvError, match="500"):
        first.reset(99, 0)  # FakeEnv raises KeyError for a task it does not have: a bug-shaped 500
    for env in (first, second, third):
        env.close()


def test_options_refuse_credentials_in_the_url() -> None:
    with pytest.raises(ValueError, match="credentials do not belong in the URL"):
        RemoteOptions(url="http://user:secret@127.0.0.1:8090")
    with pytest.raises(ValueError, match="http:// or https://"):
        RemoteOptions(url="127.0.0.1:8090")
    assert RemoteOptions(url="http://127.0.0.1:8090/").url == "http://127.0.0.1:8090"
    with pytest.raises(UsageError, match="--env-opt url="):
        get_entry("remote").parse_options({"url": "ftp://x"})
