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


HOSTILE = "\x1b]0;pwned\x07\x1b[2J\x1b[31mred\x9b1m \u202eexe.txt\u2069 \u2066x\rover"


def test_trace_escapes_terminal_controls_from_model_output(run_dir, capsys) -> None:
    lines = (run_dir / "episodes.jsonl").read_text().splitlines()
    episodes = [json.loads(line) for line in lines]
    index, replanned = next((i, e) for i, e in enumerate(episodes) if e["pipeline"] == "good" and e["replans"])
    replanned["replans"][0]["result"]["stages"][0]["raw_output"] = f"scene {HOSTILE}\nsecond line"
    replanned["instruction"] = f"stack {HOSTILE}"
    lines[index] = json.dumps(replanned)
    (run_dir / "episodes.jsonl").write_text("\n".join(lines) + "\n")
    assert main(["trace", str(run_dir), "--task", str(replanned["task"]), "--run", str(replanned["run"])]) == 0
    out = capsys.readouterr().out
    for raw in ("\x1b", "\x07", "\x9b", "\u202e", "\u2066", "\u2069", "\r"):
        assert raw not in out
    assert "< scene \\x1b]0;pwned\\x07\\x1b[2J\\x1b[31mred\\x9b1m \\u202eexe.txt\\u2069 \\u2066x\\x0dover" in out
    assert "< second line" in out and "instruction: stack \\x1b]0;pwned" in out
    assert main(["trace", str(run_dir), "--task", str(replanned["task"]), "--run", str(replanned["run"]),
                 "--json"]) == 0
    shown = capsys.readouterr().out
    assert "\x1b" not in shown and "\u202e" not in shown and json.loads(shown)["instruction"] == f"stack {HOSTILE}"
