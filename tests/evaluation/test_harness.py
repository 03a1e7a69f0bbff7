"""The evaluation harness in-process with the fake env: results, resume, refusals."""

from __future__ import annotations

import json

import pytest

from lera_flow.errors import RunConfigMismatch, UsageError
from lera_flow.agent.options import AgentOptions
from lera_flow.evaluation.harness import execute_run

from tests.evaluation import fake_world
from tests.evaluation.independent import (
    assert_close, comparable_episodes, comparable_summary, recompute, summary_numbers,
)


def request(out, **kw):  # type: ignore[no-untyped-def]
    return fake_world.spec(out, **kw)


def test_run_writes_every_file_and_summary_matches_an_independent_recount(tmp_path, monkeypatch) -> None:
    fake_world.install(monkeypatch)
    outcome = execute_run(request(tmp_path / "a", pipelines=["none", "good", "bad"]))
    run = outcome.run_dir
    for name in ("run.json", "episodes.jsonl", "summary.md", "summary.csv", "summary.json", "report.html"):
        assert (run / name).is_file(), name
    lines = (run / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 3 * 3 * 6 and outcome.summary.complete
    assert_close(recompute(run), summary_numbers(run))
    rows = {r.pipeline: r for r in outcome.summary.rows}
    assert rows["good"].metrics.SR.value == 100.0
    assert rows["bad"].failures.get("invalid_plan", 0) == sum(
        1 for line in lines if json.loads(line)["pipeline"] == "bad" and json.loads(line)["replans"])
    assert "reference (privileged, not a VLM)" in (run / "summary.md").read_text()
    assert outcome.infrastructure_failures == 0


def test_resume_after_a_torn_write_gives_the_uninterrupted_summary(tmp_path, monkeypatch) -> None:
    fake_world.install(monkeypatch)
    full = execute_run(request(tmp_path / "full")).run_dir
    part = tmp_path / "part"
    execute_run(request(part))
    lines = (part / "episodes.jsonl").read_text().splitlines(keepends=True)
    (part / "episodes.jsonl").write_text("".join(lines[:7]) + lines[7][:40])  # killed mid-line
    outcome = execute_run(request(part, resume=True))
    assert outcome.new_episodes == len(lines) - 7
    assert comparable_summary(part) == comparable_summary(full)
    assert comparable_episodes(part) == comparable_episodes(full)
    keys = [tuple(json.loads(l)[k] for k in ("pipeline", "model", "task", "run"))
            for l in (part / "episodes.jsonl").read_text().splitlines()]
    assert len(keys) == len(set(keys)) == len(lines)


def test_resume_refuses_a_different_config_and_reuse_needs_resume(tmp_path, monkeypatch) -> None:
    fake_world.install(monkeypatch)
    execute_run(request(tmp_path / "r", runs=2))
    with pytest.raises(UsageError, match="--resume"):
        execute_run(request(tmp_path / "r", runs=2))
    with pytest.raises(RunConfigMismatch, match=r"experiment\.runs"):
        execute_run(request(tmp_path / "r", runs=3, resume=True))
    with pytest.raises(RunConfigMismatch, match=r"experiment\.agent\.checker_flip_p"):
        execute_run(request(tmp_path / "r", runs=2, resume=True, agent=AgentOptions(checker_flip_p=0.1)))
    # execution settings may change on resume
    assert execute_run(request(tmp_path / "r", runs=2, resume=True, router={'max_concurrency': 3})).new_episodes == 0


def test_ctrl_c_leaves_a_resumable_directory(tmp_path, monkeypatch) -> None:
    env = fake_world.install(monkeypatch)
    full = execute_run(request(tmp_path / "full")).run_dir
    from lera_flow.agent import loop

    real_run = loop.Agent.run
    calls = {"n": 0}

    def interrupted_run(self, task_id, run):  # type: ignore[no-untyped-def]
        calls["n"] += 1
        if calls["n"] == 10:
            raise KeyboardInterrupt
        return real_run(self, task_id, run)

    monkeypatch.setattr(loop.Agent, "run", interrupted_run)
    out = tmp_path / "ctrlc"
    with pytest.raises(KeyboardInterrupt):
        execute_run(request(out))
    assert len((out / "episodes.jsonl").read_text().splitlines()) == 9
    assert json.loads((out / "summary.json").read_text())["complete"] is False
    monkeypatch.setattr(loop.Agent, "run", real_run)
    execute_run(request(out, resume=True))
    assert comparable_summary(out) == comparable_summary(full)
    assert env is not None


def test_save_frames_keeps_a_frame_after_every_step(tmp_path, monkeypatch) -> None:
    env = fake_world.install(monkeypatch)
    outcome = execute_run(request(tmp_path / "f", pipelines=["none"], runs=1, agent=AgentOptions(save_frames=True)))
    frames = {p.stem for p in (outcome.run_dir / "frames").glob("*.png")}
    for record in outcome.records:
        assert record.initial_frame_sha256 in frames
        assert all(s.frame_sha256 in frames for s in record.steps)
    assert env.observed_images == sum(len(r.steps) + 1 for r in outcome.records)
    # without --save-frames the Oracle renders once per failed episode: at its first reported
    # failure, the frame the report shows
    env.observed_images = 0
    plain = execute_run(request(tmp_path / "g", pipelines=["none"], runs=1))
    failed = [r for r in plain.records if any(not s.checker_success for s in r.steps)]
    assert failed and env.observed_images == len(failed)
    kept = {p.stem for p in (plain.run_dir / "frames").glob("*.png")}
    for record in failed:
        first = next(s for s in record.steps if not s.checker_success)
        assert first.frame_sha256 in kept
