"""The CLI on the VirtualHome suites: ``lera-flow tasks`` and ``lera-flow run`` with ``--env-opt suite=eai``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lera_flow.cli import main


def test_tasks_lists_the_eai_suite_by_category(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tasks", "--env", "virtualhome", "--env-opt", "suite=eai"]) == 0
    out = capsys.readouterr().out
    assert "VirtualHome EAI" in out and "in 26 categories" in out
    assert "Wash dishes with dishwasher" in out and "inside_closed_container" in out


def test_tasks_names_a_bad_option(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tasks", "--env", "virtualhome", "--env-opt", "suite=eia"]) == 2
    assert "suite" in capsys.readouterr().err


def test_run_on_a_few_eai_tasks_prints_table_one(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    code = main(["run", "--env", "virtualhome", "--env-opt", "suite=eai", "--pipeline", "none", "ra",
                 "--model", "reference", "--tasks", "1-5", "--out", str(out), "--no-progress"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "| Oracle (no replanning) |" in printed and "| ra | reference (privileged, not a VLM) |" in printed
    config = json.loads((out / "run.json").read_text())
    assert config["spec"]["env_options"]["suite"] == "eai"
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    by_key = {(r["pipeline"], r["task"]): r for r in records}
    assert by_key[("none", 1)]["success"]  # an unchanged task
    assert not by_key[("none", 2)]["success"] and by_key[("ra", 2)]["success"]  # a variant, repaired
    assert by_key[("ra", 2)]["replans"]
