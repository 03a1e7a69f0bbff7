"""``lera-flow run`` through the CLI entry point (in-process, fake env)."""

from __future__ import annotations

import json

from lera_flow.cli import main

from tests.evaluation import fake_world


def argv(out, *pipelines: str, extra=()) -> list[str]:  # type: ignore[no-untyped-def]
    return ["run", "--env", "fake", "--jobs", "1", "--pipeline", *pipelines, "--model", "reference", "--tasks", "1,2",
            "--runs", "3", "--out", str(out), "--cache-mode", "off", "--no-progress", *extra]


def test_run_prints_table_one_and_the_report_path(tmp_path, monkeypatch, capsys) -> None:
    fake_world.install(monkeypatch)
    assert main(argv(tmp_path / "a", "none", "good", "bad")) == 0  # invalid plans are results
    out = capsys.readouterr().out
    assert "| Agent | Model | Episodes | SR ↑ | GCR ↑ | SRep ↑ | SRep (code) ↑ | SRep (paper) ↑ |" in out
    assert "|\nSRep: tasks (VirtualHome: categories) without a replan are n/a" in out  # the line under the table
    assert "SRep (code) is SRep as the official LERa code computes it" in out
    assert "| Oracle (no replanning) | - | 6 |" in out
    assert "reference (privileged, not a VLM)" in out
    assert f"report: {tmp_path / 'a' / 'report.html'}" in out
    run = json.loads((tmp_path / "a" / "run.json").read_text())
    assert run["spec"]["pipelines"] == ["none", "good", "bad"]
    assert run["tasks"] == [1, 2] and run["runs"] == 3
    assert run["spec"]["router"]["cache_mode"] == "off" and run["spec"]["jobs"] == 1


def test_provider_errors_give_exit_code_1_and_config_errors_2(tmp_path, monkeypatch, capsys) -> None:
    fake_world.install(monkeypatch)
    assert main(argv(tmp_path / "b", "flaky")) == 1
    assert "provider errors" in capsys.readouterr().out
    assert main(argv(tmp_path / "b", "flaky")) == 2  # exists, no --resume
    assert "--resume" in capsys.readouterr().err
    assert main(argv(tmp_path / "c", "good", extra=("--tasks", "99"))) == 2
    assert main(argv(tmp_path / "b", "flaky", extra=("--resume", "--runs", "4"))) == 2
    assert "experiment.runs" in capsys.readouterr().err


def test_each_failure_cause_is_printed_once_with_a_count(tmp_path, monkeypatch, capsys) -> None:
    fake_world.install(monkeypatch)
    assert main(argv(tmp_path / "f", "flaky")) == 1
    out = capsys.readouterr().out
    records = [json.loads(line) for line in (tmp_path / "f" / "episodes.jsonl").read_text().splitlines()]
    failed = sum(1 for r in records if r["failure"] == "provider_error")
    assert failed >= 2
    assert f"{failed} episodes ended in provider errors" in out
    causes = [line.strip() for line in out.splitlines() if "×" in line]
    assert causes == [f"{failed} × ProviderUnavailable: openai (x): 500 [a retry may help] (stage look, reference)"]


def test_one_failed_episode_is_singular(tmp_path, monkeypatch, capsys) -> None:
    from tests.agent.fake_env import FakeEnv

    fake_world.install(monkeypatch, FakeEnv(drops={(1, 0): {0}}))  # only task 1, run 0 drops
    args = argv(tmp_path / "g", "flaky")
    args[args.index("--runs") + 1] = "1"
    assert main(args) == 1
    out = capsys.readouterr().out
    assert "1 episode ended in provider errors" in out and "  1 × ProviderUnavailable" in out


def test_run_json_is_the_summary_the_paths_and_the_causes(tmp_path, monkeypatch, capsys) -> None:
    fake_world.install(monkeypatch)
    assert main(argv(tmp_path / "j", "none", "flaky", extra=("--json",))) == 1
    payload = json.loads(capsys.readouterr().out)  # the whole stdout is one JSON document
    assert payload["run_dir"] == str(tmp_path / "j") and payload["report"].endswith("report.html")
    assert payload["new_episodes"] == 12
    assert [row["agent_label"] for row in payload["summary"]["rows"]] == ["Oracle (no replanning)", "flaky"]
    assert payload["failure_causes"][0]["cause"].startswith("ProviderUnavailable: openai (x): 500")
