"""Cache truth, end to end against a stochastic loopback model: a recorded run replays exactly
(whatever the concurrency, processes or executor), runs are independent samples, the shared
scope makes one call per prompt, the address is part of a call's identity, a replay miss keeps
the finished episodes, and provider errors are never stored while refusals are."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from lera_flow.cache.response_store import ResponseCache
from lera_flow.cli import main
from tests.fakeserver import FakeOpenAIServer, FakeReply, stochastic
from tests.regression.expected import CACHE_KEYS, first_difference, run_episodes, run_summary

GOOD = "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
PLANS = [GOOD, "[pick('cyan block'), locate('red bowl'), place('red bowl'), done()]", "[done()]"]
REFUSAL = "I'm sorry, but I can't help with moving objects."


@pytest.fixture(autouse=True)
def _key(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-loopback-only")


def run_args(out: Path, url: str, cache: Path, mode: str, *extra: str, runs: int = 8) -> list[str]:
    """Task 1 with its first place always dropping: each episode replans at least once."""
    return ["run", "--env", "tabletop", "--env-opt", "drop_probability=1", "--env-opt", "drop_places=1",
            "--pipeline", "ra", "--model", "openai/fake-vlm", "--tasks", "1", "--runs", str(runs),
            "--api-base", url, "--retries", "0", "--timeout", "30", "--cache-mode", mode,
            "--cache-dir", str(cache), "--no-progress", "--out", str(out), *extra]


def summary(run_dir: Path) -> dict:
    return json.loads((run_dir / "summary.json").read_text())


def same_run(recorded: Path, replayed: Path) -> None:
    problem = first_difference(run_episodes(recorded, ignore=CACHE_KEYS), run_episodes(replayed, ignore=CACHE_KEYS),
                               "episodes")
    problem = problem or first_difference(run_summary(recorded, ignore=CACHE_KEYS),
                                          run_summary(replayed, ignore=CACHE_KEYS), "summary")
    assert problem is None, problem


def record_then_replay(tmp_path: Path, *record_flags: str, runs: int = 8) -> tuple[Path, Path, int]:
    with FakeOpenAIServer(stochastic(PLANS, delay_s=0.05)) as server:
        recorded = tmp_path / "recorded"
        assert main(run_args(recorded, server.url, tmp_path / "cache", "record", *record_flags, runs=runs)) == 0
        requests = len(server.chat_requests)
        replayed = tmp_path / "replayed"
        assert main(run_args(replayed, server.url, tmp_path / "cache", "replay", "--jobs", "1",
                             "--max-concurrency", "1", runs=runs)) == 0
        assert len(server.chat_requests) == requests  # the replay asked the server nothing
    return recorded, replayed, requests


def test_a_concurrent_recording_replays_exactly_and_every_call_reached_the_provider(tmp_path: Path) -> None:
    recorded, replayed, requests = record_then_replay(tmp_path, "--jobs", "2", "--max-concurrency", "8")
    same_run(recorded, replayed)
    made = summary(recorded)
    assert made["model_calls"] == requests and made["provider_calls"] == requests and made["cache_hits"] == 0
    again = summary(replayed)
    assert again["cache_hits"] == requests and again["provider_calls"] == 0 and again["cache_scope"] == "episode"
    episodes = run_episodes(recorded)
    answers = {s["raw_output"] for e in episodes for r in e["replans"] for s in r["result"]["stages"]}
    assert len(answers) > 1  # the model really was stochastic: a shared answer would show as one


def test_the_terminal_and_json_say_what_went_where(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with FakeOpenAIServer(stochastic(PLANS)) as server:
        assert main(run_args(tmp_path / "a", server.url, tmp_path / "cache", "record", "--jobs", "1",
                             runs=3)) == 0
        calls = len(server.chat_requests)
        assert f"{calls} model calls: {calls} to the provider, 0 from the cache" in capsys.readouterr().out
        assert main(run_args(tmp_path / "b", server.url, tmp_path / "cache", "replay", "--jobs", "1", "--json",
                             runs=3)) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["model_calls"] == f"{calls} model calls: 0 to the provider, {calls} from the cache"
    assert payload["summary"]["cache_hits"] == calls
    assert f"{calls} model calls: 0 to the provider" in (tmp_path / "b" / "summary.md").read_text()


def test_a_recording_on_ray_replays_exactly(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    recorded, replayed, requests = record_then_replay(tmp_path, "--executor", "ray", "--jobs", "2",
                                                      "--max-concurrency", "8", runs=4)
    same_run(recorded, replayed)
    assert summary(recorded)["provider_calls"] == requests


def test_the_prompt_scope_makes_one_call_for_equal_prompts_in_flight(tmp_path: Path) -> None:
    with FakeOpenAIServer(FakeReply.of(GOOD, delay_s=0.5)) as server:
        out = tmp_path / "shared"
        assert main(run_args(out, server.url, tmp_path / "cache", "record", "--jobs", "1", "--max-concurrency",
                             "8", "--cache-scope", "prompt")) == 0
        assert len(server.chat_requests) == 1  # 8 episodes asked the same first question at once
    made = summary(out)
    assert made["model_calls"] == 8 and made["provider_calls"] == 1 and made["shared_hits"] == 7
    assert made["cache_scope"] == "prompt"
    assert "runs are not independent samples" in (out / "summary.md").read_text()


def test_the_episode_scope_asks_every_run_although_the_prompts_are_equal(tmp_path: Path) -> None:
    with FakeOpenAIServer(FakeReply.of(GOOD, delay_s=0.2)) as server:
        out = tmp_path / "independent"
        assert main(run_args(out, server.url, tmp_path / "cache", "record", "--jobs", "1",
                             "--max-concurrency", "8")) == 0
        assert len(server.chat_requests) == 8
        prompts = {r.all_text() for r in server.chat_requests}
    assert len(prompts) == 1 and summary(out)["cache_hits"] == 0


def test_another_api_base_misses_the_cache(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with FakeOpenAIServer(FakeReply.of(GOOD)) as server:
        assert main(run_args(tmp_path / "a", server.url, tmp_path / "cache", "record", "--jobs", "1",
                             runs=2)) == 0
    capsys.readouterr()
    dead = "http://127.0.0.1:1/v1"
    assert main(run_args(tmp_path / "b", dead, tmp_path / "cache", "record", "--jobs", "1", runs=2)) == 1
    made = summary(tmp_path / "b")
    assert made["cache_hits"] == 0 and made["missing"] == {"provider_error": 2}  # not task results
    assert "provider errors" in capsys.readouterr().out


def test_a_replay_miss_names_the_episode_and_resume_records_the_rest(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with FakeOpenAIServer(stochastic(PLANS)) as server:
        assert main(run_args(tmp_path / "rec", server.url, tmp_path / "cache", "record", "--jobs", "1",
                             runs=2)) == 0
        before = len(server.chat_requests)
        out = tmp_path / "more"
        assert main(run_args(out, server.url, tmp_path / "cache", "replay", "--jobs", "1", runs=4)) == 2
        err = capsys.readouterr().err
        # runs 2 and 3 were never recorded; episodes run side by side, so either may miss first
        assert re.search(r"replay cache miss in stage 'replan' for model 'openai/fake-vlm' at task 1 run [23] ", err)
        assert "--cache-mode record --resume" in err
        kept = run_episodes(out)
        assert [(e["task"], e["run"]) for e in kept] == [(1, 0), (1, 1)]
        assert summary(out)["complete"] is False
        assert len(server.chat_requests) == before
        assert main(run_args(out, server.url, tmp_path / "cache", "record", "--jobs", "1", "--resume",
                             runs=4)) == 0
        resumed_calls = len(server.chat_requests) - before
    done = summary(out)
    assert done["complete"] and done["episodes"] == 4
    assert done["provider_calls"] == resumed_calls  # the first two episodes were not asked again


def test_provider_errors_are_never_stored_and_a_refusal_replays(tmp_path: Path) -> None:
    with FakeOpenAIServer(FakeReply.of(REFUSAL)) as server:
        # one episode at a time: run 0 is refused (a refusal ends the replan: no re-ask), then a 429 and a 500
        server.enqueue(REFUSAL, FakeReply.rate_limited(0), FakeReply.server_error(500))
        first = tmp_path / "first"
        assert main(run_args(first, server.url, tmp_path / "cache", "record", "--jobs", "1",
                             "--max-concurrency", "1", runs=3)) == 1
        made = summary(first)
        assert made["rows"][0]["failures"] == {"refusal": 1} and made["missing"] == {"provider_error": 2}
        url = server.url
    texts = [value.text for _, value in ResponseCache(tmp_path / "cache", "replay").items()]
    assert texts and set(texts) == {REFUSAL}
    assert not any("rate limit" in t or "internal error" in t for t in texts)
    replayed = tmp_path / "replayed"
    assert main(run_args(replayed, url, tmp_path / "cache", "replay", "--jobs", "1", runs=1)) == 0
    [episode] = run_episodes(replayed)
    assert episode["failure"] == "refusal"
    assert episode["replans"][0]["result"]["stages"][0]["raw_output"] == REFUSAL
