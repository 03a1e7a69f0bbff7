"""``lera-flow trace``: one episode's steps, replans and stage outputs from a run directory."""

from __future__ import annotations

import json

import pytest

from lera_flow.cli import main
from tests.evaluation import fake_world


@pytest.fixture
def run_dir(tmp_path, monkeypatch, capsys):  # type: ignore[no-untyped-def]
    fake_world.install(monkeypatch)
    out = tmp_path / "r"
    assert main(["run", "--env", "fake", "--jobs", "1", "--pipeline", "none", "good", "--runs", "2", "--out", str(out),
                 "--cache-mode", "off", "--no-progress"]) == 0
    capsys.readouterr()
    return out


def test_trace_shows_steps_replans_and_stage_outputs(run_dir, capsys) -> None:
    episodes = [json.loads(l) for l in (run_dir / "episodes.jsonl").read_text().splitlines()]
    replanned = next(e for e in episodes if e["pipeline"] == "good" and e["replans"])
    assert main(["trace", str(run_dir), "--task", str(replanned["task"]), "--run", str(replanned["run"])]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"good @ reference, task {replanned['task']} run {replanned['run']}")
    assert "checker: FAILED" in out and "replan 1" in out and "stage look" in out and "new plan:" in out
    first = replanned["replans"][0]["result"]["stages"][0]["raw_output"].splitlines()[0]
    assert f"< {first}" in out


def test_trace_json_is_the_record_and_missing_episodes_are_errors(run_dir, capsys) -> None:
    assert main(["trace", str(run_dir), "--task", "1", "--run", "0", "--pipeline", "none", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["pipeline"] == "none" and record["task"] == 1 and record["run"] == 0
    assert main(["trace", str(run_dir), "--task", "99", "--run", "0"]) == 2
    assert "no episode for task 99" in capsys.readouterr().err
