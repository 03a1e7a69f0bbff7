"""docs/pipelines.md and its example lab folder (docs/examples/my-lab) stay true."""

from __future__ import annotations

import json
import re
from pathlib import Path

from lera_flow.pipeline.pipeline_spec import AGENT_INPUTS

ROOT = Path(__file__).resolve().parent.parent
GUIDE = ROOT / "docs" / "pipelines.md"
LAB = ROOT / "docs" / "examples" / "my-lab"
HINTS = json.loads((ROOT / "docs" / "examples" / "hints.json").read_text(encoding="utf-8"))


def test_the_guide_documents_every_input_name_with_its_kind() -> None:
    rows = dict(re.findall(r"^\| `([a-z_]+)` \| ([a-z]+) \|", GUIDE.read_text(encoding="utf-8"), flags=re.M))
    assert rows == dict(AGENT_INPUTS)


def test_the_lab_folder_validates() -> None:
    from lera_flow.cli import main

    assert main(["validate", str(LAB)]) == 0


def test_the_lab_pipeline_finds_its_own_stage_in_the_sibling_folder_and_runs() -> None:
    from lera_flow import replan_result

    result = replan_result(
        instruction="put the cyan block in the red bowl",
        image=ROOT / "docs" / "frames" / "tabletop_after_drop.png",
        plan=HINTS["plan"],
        failed_action="place('red bowl')",
        pipeline=str(LAB / "pipelines" / "look-check-replan.yaml"),
        model="reference",
        hints=HINTS,
    )
    assert result.plan is not None and str(result.plan) == HINTS["plan"]
    assert [s.stage for s in result.stages] == ["look", "check", "replan"]
    check = result.stages[1]
    assert check.uses == "check_preconditions"
    assert "The action place('red bowl') did not succeed." in check.prompt_text
    assert check.raw_output in result.stages[2].prompt_text  # replan reads the check as its explanation


def test_the_guide_shows_the_lab_stage_spec_as_it_is() -> None:
    """The YAML shown for check_preconditions is the file's, comments aside."""
    shown = re.search(r"```yaml\n(name: check_preconditions\n.*?)```", GUIDE.read_text(encoding="utf-8"), flags=re.S)
    assert shown is not None
    strip = lambda text: [line.split("  #")[0].rstrip() for line in text.splitlines()  # noqa: E731
                          if line.strip() and not line.lstrip().startswith("#")]
    assert strip(shown.group(1)) == strip((LAB / "stages" / "check_preconditions.yaml").read_text(encoding="utf-8"))


def test_a_run_of_the_lab_pipeline_labels_it_by_its_name(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from lera_flow.cli import main

    path = str(LAB / "pipelines" / "look-check-replan.yaml")
    assert main(["run", "--env", "tabletop", "--pipeline", path, "--model", "reference", "--tasks", "1",
                 "--runs", "2", "--jobs", "1", "--out", str(tmp_path / "run"), "--cache-mode", "off",
                 "--no-progress"]) == 0
    table = capsys.readouterr().out
    assert "| look-check-replan | reference (privileged, not a VLM) | 2 |" in table
    summary = json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))
    assert [row["agent_label"] for row in summary["rows"]] == ["look-check-replan"]
    assert "<h3>look-check-replan / reference (privileged, not a VLM)" in (tmp_path / "run" / "report.html").read_text(
        encoding="utf-8")
