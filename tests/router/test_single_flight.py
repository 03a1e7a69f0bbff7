"""One provider call per identity in flight: equal calls at once (threads, processes) wait
for the first one's answer; a failed call leaves nothing behind for the next to reuse."""

from __future__ import annotations

import multiprocessing as mp
import threading
from pathlib import Path

import pytest

from lera_flow.cache.keys import SampleIdentity
from lera_flow.cache.response_store import ResponseCache
from lera_flow.router.router import Router
from lera_flow.router.settings import RouterSettings
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.router.builders import request


def router(url: str, cache_dir: Path, scope: str = "prompt") -> Router:
    settings = RouterSettings(api_base=url, retries=0, timeout_s=120, cache_scope=scope)  # type: ignore[arg-type]
    return Router(settings, ResponseCache(cache_dir, "record"))


def _complete_many(r: Router, n: int) -> list:
    out: list = []
    threads = [threading.Thread(target=lambda: out.append(r.complete(request()))) for _ in range(n)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return out


def test_eight_equal_calls_in_flight_make_one_provider_call(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("OPENAI_API_KEY", "sk-loopback-only")
    with FakeOpenAIServer(FakeReply.of("one answer", delay_s=0.5)) as server:
        completions = _complete_many(router(server.url, tmp_path), 8)
        assert len(server.chat_requests) == 1
    assert [c.text for c in completions] == ["one answer"] * 8
    assert sum(not c.cache_hit for c in completions) == 1


def _worker(url: str, cache_dir: str, n: int, results) -> None:  # type: ignore[no-untyped-def]
    import os

    os.environ["OPENAI_API_KEY"] = "sk-loopback-only"
    completions = _complete_many(router(url, Path(cache_dir)), n)
    results.put([c.text for c in completions])


def test_equal_calls_in_two_processes_make_one_provider_call(tmp_path: Path) -> None:
    ctx = mp.get_context("spawn")
    results = ctx.Queue()
    with FakeOpenAIServer(FakeReply.of("shared", delay_s=1.5)) as server:
        workers = [ctx.Process(target=_worker, args=(server.url, str(tmp_path), 4, results)) for _ in range(2)]
        for worker in workers:
            worker.start()
        texts = [results.get(timeout=120) for _ in workers]
        for worker in workers:
            worker.join(30)
        assert texts == [["shared"] * 4, ["shared"] * 4]  # (a call that failed would be missing here)
        assert len(server.chat_requests) == 1


def test_a_failed_call_is_not_stored_and_the_next_caller_asks_again(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("OPENAI_API_KEY", "sk-loopback-only")
    from lera_flow.errors import ProviderError

    with FakeOpenAIServer(FakeReply.of("fine")) as server:
        server.enqueue(FakeReply.server_error(503), FakeReply.rate_limited(0))
        r = router(server.url, tmp_path)
        for _ in range(2):
            with pytest.raises(ProviderError):
                r.complete(request())
        assert not list(r.cache.items())  # type: ignore[union-attr]
        assert r.complete(request()).text == "fine" and len(server.chat_requests) == 3


def test_each_sample_of_an_equal_prompt_is_its_own_call_in_the_episode_scope(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("OPENAI_API_KEY", "sk-loopback-only")
    answers = iter(["a", "b", "c"])
    with FakeOpenAIServer(lambda req: FakeReply.of(next(answers))) as server:
        r = router(server.url, tmp_path, scope="episode")

        def sample(run: int) -> object:
            return request().model_copy(update={"sample": SampleIdentity(
                env="tabletop", task=1, run=run, stage="look", ordinal=0)})

        texts = [r.complete(sample(run)).text for run in (0, 1, 2)]
        assert texts == ["a", "b", "c"] and len(server.chat_requests) == 3
        assert [r.complete(sample(run)).text for run in (0, 1, 2)] == texts  # each replays its own
        assert len(server.chat_requests) == 3
