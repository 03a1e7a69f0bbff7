"""Whole runs with a voting pipeline: a majority of 5 beats one answer of a model that is right
half the time; calls count every sample; a recorded voting run replays sample by sample."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lera_flow.cli import main
from tests.evaluation.independent import comparable_episodes
from tests.regression.expected import CACHE_KEYS
from tests.evaluation.stochastic_vlm import RIGHT, StochasticReplanner, plurality_winner
from tests.fakeserver import FakeOpenAIServer

RUNS = 16
SEED = 1
"""Over 16 episodes, seeds 0-7 give the single answer 6-10 successes and the plurality of 5
7-14 (mean 8.1 against 11.4, the expected 50% against 71%); seed 1 gives 7 against 12."""


def run_args(out: Path, url: str, pipeline: str, *extra: str, runs: int = RUNS) -> list[str]:
    """Task 1, the first place always drops, one replan: the episode succeeds iff the plan is right."""
    return ["run", "--env", "tabletop", "--env-opt", "drop_probability=1", "--env-opt", "drop_places=1",
            "--agent-opt", "max_replans=1", "--pipeline", pipeline, "--model", "openai/fake-vlm",
            "--tasks", "1", "--runs", str(runs), "--jobs", "1", "--max-concurrency", "1",
            "--api-base", url, "--retries", "0", "--timeout", "30", "--no-progress", "--out", str(out),
            *extra]


def row_of(out: Path) -> dict:  # type: ignore[type-arg]
    return json.loads((out / "summary.json").read_text())["rows"][0]


@pytest.fixture(autouse=True)
def _key(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-loopback-only")


def test_a_majority_of_five_beats_one_answer_and_every_sample_is_a_call(tmp_path: Path) -> None:
    rows, said = {}, {}
    for pipeline in ("ra", "ra-vote"):
        said[pipeline] = StochasticReplanner(seed=SEED)  # the same answer stream for both
        with FakeOpenAIServer(said[pipeline]) as server:
            main(run_args(tmp_path / pipeline, server.url, pipeline, "--cache-mode", "off"))
            rows[pipeline] = row_of(tmp_path / pipeline), len(server.chat_requests)
    (single, single_calls), (voted, voted_calls) = rows["ra"], rows["ra-vote"]
    # one episode at a time, one call at a time: the answers come in episode order, 5 per vote
    answers = said["ra-vote"].sequence
    pluralities = [plurality_winner(answers[i:i + 5]) for i in range(0, len(answers), 5)]
    assert voted["successes"] == sum(p == RIGHT for p in pluralities)
    assert single["successes"] == said["ra"].sequence.count(RIGHT)
    assert single_calls == single["usage"]["model_calls"] == RUNS
    assert voted_calls == voted["usage"]["model_calls"] == 5 * RUNS
    assert voted["usage"]["votes"] == RUNS and voted["usage"]["samples"] == 5 * RUNS
    assert "votes" not in single["usage"]  # a row that never voted is written as before
    assert voted["successes"] >= single["successes"] + 3, (single["successes"], voted["successes"])
    records = [json.loads(line) for line in (tmp_path / "ra-vote" / "episodes.jsonl").read_text().splitlines()]
    for record in records:
        stage = record["replans"][0]["result"]["stages"][0]
        plans = [s["plan"] for s in stage["samples"]]
        assert len(plans) == 5 and all(p is not None for p in plans)
        chosen = stage["vote"]["chosen"]
        right = stage["samples"][chosen]["raw_output"].endswith(RIGHT)
        assert record["success"] is right  # the chosen sample's plan is what ran
    overruled = sum(r["replans"][0]["result"]["stages"][0]["vote"]["overruled_first"] for r in records)
    assert voted["usage"]["vote_overruled"] == overruled > 0
    summary = (tmp_path / "ra-vote" / "summary.md").read_text()
    assert "## Votes" in summary and f"| {RUNS} | 5.0 | {overruled} (" in summary
    report = (tmp_path / "ra-vote" / "report.html").read_text()
    assert report.count('<table class="samples">') == RUNS
    assert "Vote (majority) over 5 samples" in report and "Samples per vote" in report


def test_a_recorded_voting_run_replays_every_sample(tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    with FakeOpenAIServer(StochasticReplanner(seed=1)) as server:
        assert main(run_args(tmp_path / "rec", server.url, "ra-vote", "--cache-mode", "record",
                             "--cache-dir", str(cache), "--max-concurrency", "8", runs=3)) in (0, 1)
        assert len(server.chat_requests) == 15  # 3 runs x 5 samples, each its own sample identity
        dead_url = server.url  # nothing listens there once the server stops: a live call would fail
    assert main(run_args(tmp_path / "rep", dead_url, "ra-vote", "--cache-mode", "replay",
                         "--cache-dir", str(cache), "--max-concurrency", "8", runs=3)) in (0, 1)

    def without_hits(value):  # type: ignore[no-untyped-def]
        if isinstance(value, dict):
            return {k: without_hits(v) for k, v in value.items() if k not in CACHE_KEYS | {"provider_attempts"}}
        if isinstance(value, list):
            return [without_hits(v) for v in value]
        return value

    recorded, replayed = comparable_episodes(tmp_path / "rec"), comparable_episodes(tmp_path / "rep")
    assert without_hits(recorded) == without_hits(replayed)
    samples = [s for r in replayed for s in r["replans"][0]["result"]["stages"][0]["samples"]]
    assert len(samples) == 15 and all(s["cache_hit"] for s in samples)
    assert len({s["raw_output"] for s in samples}) > 1  # fifteen draws, not one answer fifteen times
