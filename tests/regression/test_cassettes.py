"""The committed cassettes are complete, small, secret-free and as varied as the issue asks.

These checks read the files only (no replay): every recording has its cassette
and expected files, covers tasks 1-10 x runs 0-1, stores images by hash only,
contains no API key, and the simulated VLM's answers in it really show the
surface forms and mistakes the regression suite is meant to exercise.
"""

from __future__ import annotations

import json
import re

import pytest

from lera_flow.cache.cassettes import CASSETTE_FORMAT, read_cassette
from tests.regression import expected
from tests.regression.recordings import CASSETTE_DIR, FAKE_API_KEY, RECORDINGS, RUNS, SIM_MODEL, Recording

pytestmark = pytest.mark.regression

MAX_CASSETTE_BYTES = 250_000  # the friction grasp (issue 21) makes more replans: 39-42 per 20 episodes, not 30
MAX_EXPECTED_BYTES = 1_500_000


def committed_files() -> list:
    return sorted(p for p in CASSETTE_DIR.rglob("*") if p.is_file())


@pytest.mark.parametrize("rec", RECORDINGS, ids=lambda r: r.name)
def test_each_recording_is_complete_and_small(rec: Recording) -> None:
    header = json.loads(rec.cassette.read_text(encoding="utf-8").splitlines()[0])
    assert header["format"] == CASSETTE_FORMAT
    entries = read_cassette(rec.cassette)
    keys = [k for k, _ in entries]
    assert keys == sorted(keys) and len(set(keys)) == len(keys)
    assert {v.model for _, v in entries} == {rec.model}
    assert rec.cassette.stat().st_size < MAX_CASSETTE_BYTES
    assert rec.expected_episodes.stat().st_size < MAX_EXPECTED_BYTES
    episodes = expected.load_episodes(rec.expected_episodes)
    scenarios = {(e["task"], e["run"]) for e in episodes}
    assert scenarios == {(t, r) for t in range(1, 11) for r in range(RUNS)}
    assert {(e["pipeline"], e["model"]) for e in episodes} == {(rec.pipeline, rec.model)}
    summary = expected.load_summary(rec.expected_summary)
    assert summary["episodes"] == len(episodes) and summary["complete"]


def test_no_committed_file_holds_a_key_or_image_bytes() -> None:
    files = committed_files()
    assert files
    for path in files:
        data = path.read_bytes()
        assert FAKE_API_KEY.encode() not in data, path
        if path.suffix == ".md":
            continue
        assert b"Bearer" not in data and b"data:image" not in data and b"iVBORw0KGgo" not in data, path
        assert not re.search(rb"sk-[A-Za-z0-9_-]{16,}", data), path


def test_the_simulated_vlm_answers_are_varied_and_sometimes_wrong() -> None:
    outputs: list[str] = []
    parse_errors: list[str] = []
    failures: set[str] = set()
    for rec in RECORDINGS:
        if rec.model != SIM_MODEL:
            continue
        for episode in expected.load_episodes(rec.expected_episodes):
            if episode["failure"]:
                failures.add(episode["failure"])
            for replan in episode["replans"]:
                for stage in replan["result"]["stages"]:
                    parse_errors += stage["parse_errors"]
        outputs += [v.text for _, v in read_cassette(rec.cassette)]
    text = "\n".join(outputs)
    for marker in ("```python", "\n1. ", '{\n  "action"', '["locate(', "place_on_top_of(", "New plan: [",
                   "- locate(", "Scene:", "Corrected plan:"):
        assert marker in text, f"no recorded answer contains {marker!r}"
    assert " cube'" in text, "a wrong object name (e.g. 'blue cube') was recorded"
    assert any("unknown object" in e for e in parse_errors), "a wrong object name triggered a re-ask"
    assert failures, "some episodes fail (goal not reached, replan limit or invalid plan)"
