"""``lera-flow validate``: ok lines for good files, located errors and exit 2 for bad ones."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.cli import main
from lera_flow.commands.validate import detect_kind

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "bad_inputs" / "config"
SHIPPED = sorted(
    str(p) for folder in ("pipelines", "stages", "action_schemas") for p in (ROOT / folder).glob("*.yaml")
)


def test_every_shipped_file_validates(capsys: pytest.CaptureFixture[str]) -> None:
    assert len(SHIPPED) >= 10
    assert main(["validate", *SHIPPED]) == 0
    out = capsys.readouterr().out
    assert out.count("ok: ") == len(SHIPPED)


def test_a_bad_file_prints_location_and_suggestion_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    bad = str(CORPUS / "pipelines" / "dangling_stage_ref.yaml")
    good = str(ROOT / "pipelines" / "lera.yaml")
    assert main(["validate", good, bad]) == 2
    captured = capsys.readouterr()
    assert f"ok: {good}" in captured.out
    assert "dangling_stage_ref.yaml:11:20:" in captured.err
    assert "Did you mean 'explain.output'?" in captured.err
    assert "Traceback" not in captured.err
    assert "1 of 2 file(s) have errors" in captured.err


def test_every_corpus_file_fails_validation_without_a_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    files = sorted(str(p) for p in CORPUS.glob("*/*.yaml"))
    assert main(["validate", "--search-path", str(CORPUS), *files]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert sum(line.startswith("error: ") for line in captured.err.splitlines()) == len(files)


def test_a_missing_file_is_an_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["validate", str(tmp_path / "nope.yaml")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_kind_comes_from_the_folder_or_the_keys(tmp_path: Path) -> None:
    assert detect_kind(ROOT / "stages" / "look.yaml") == "stage"
    loose = tmp_path / "x.yaml"
    loose.write_text("name: x\nstages: {}\noutput: a.output\n")
    assert detect_kind(loose) == "pipeline"
    loose.write_text("name: x\nactions: {}\n")
    assert detect_kind(loose) == "action-schema"


def test_a_file_of_unknown_kind_is_reported(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    loose = tmp_path / "x.yaml"
    loose.write_text("hello: world\n")
    assert main(["validate", str(loose)]) == 2
    assert "cannot tell what kind of file" in capsys.readouterr().err
