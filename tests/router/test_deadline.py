"""A model server that drips, never ends or declares a huge answer: the call timeout bounds the
whole call, an answer has a size limit, and the episode ends as provider_error with the reason."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from lera_flow.cli import main
from lera_flow.errors import BadResponseError, ProviderTimeout
from lera_flow.router import Router, RouterSettings
from lera_flow.router.deadline import MAX_ANSWER_BYTES
from lera_flow.router.litellm_provider import warm_litellm
from tests.agent import fake_env
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.router.builders import request

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"


@pytest.fixture(autouse=True, scope="module")
def litellm_warm() -> None:
    """litellm's import and first call take seconds; the bounds below are about the call."""
    warm_litellm()


def router(server: FakeOpenAIServer, timeout_s: float = 2.0) -> Router:
    return Router(RouterSettings(model="openai/fake", api_base=server.url, api_key="sk-loopback",  # type: ignore[arg-type]
                                 retries=0, timeout_s=timeout_s, cache_mode="off"))


def test_a_dripping_answer_ends_at_the_call_timeout() -> None:
    with FakeOpenAIServer(FakeReply.drip("The scene is fine. " * 20, seconds_per_byte=0.1)) as server:
        started = time.monotonic()
        with pytest.raises(ProviderTimeout) as err:
            router(server).complete(request(model="openai/fake"))
        took = time.monotonic() - started
        assert server.chat_requests  # the call did reach the server, and was cut short there
    assert took < 6.0  # the whole answer would take more than 60 s; every read is quick
    assert "2 s" in str(err.value)


def test_an_endless_chunked_answer_is_refused_at_the_size_limit() -> None:
    with FakeOpenAIServer(FakeReply.endless()) as server:
        with pytest.raises(BadResponseError) as err:
            router(server, timeout_s=60).complete(request(model="openai/fake"))
    assert f"over {MAX_ANSWER_BYTES:,} bytes" in str(err.value)


def test_an_answer_that_declares_a_huge_size_is_refused_at_once() -> None:
    with FakeOpenAIServer(FakeReply.huge()) as server:
        started = time.monotonic()
        with pytest.raises(BadResponseError) as err:
            router(server, timeout_s=60).complete(request(model="openai/fake"))
    assert "declares 10,737,418,240 bytes" in str(err.value) and time.monotonic() - started < 10


def test_run_with_a_dripping_model_ends_the_episode_as_provider_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(fake_env, "build_fake_env", lambda options: fake_env.FakeEnv(drop_probability=1.0,
                                                                                     drop_places=1))
    out = tmp_path / "run"
    with FakeOpenAIServer(FakeReply.drip(f"New plan:\n{PLAN}", seconds_per_byte=0.1)) as server:
        started = time.monotonic()
        code = main(["run", "--env", "fake", "--pipeline", "ra", "--model", "openai/fake-vlm", "--api-base",
                     server.url, "--tasks", "1", "--runs", "1", "--jobs", "1", "--timeout", "2", "--retries", "0",
                     "--cache-mode", "off", "--no-progress", "--out", str(out)])
        took = time.monotonic() - started
        assert server.chat_requests
    record = json.loads((out / "episodes.jsonl").read_text().splitlines()[0])
    assert code == 1 and record["failure"] == "provider_error"
    assert "within 2 s" in json.dumps(record)
    assert took < 20.0  # the answer alone would drip for more than 30 s
