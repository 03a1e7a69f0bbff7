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
    assert "| Agent | Model | Episodes | SR ↑ | GCR ↑ | SRep (code) ↑ | SRep (paper) ↑ |" in out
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
