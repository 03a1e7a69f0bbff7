"""A pipeline stored beside its own ``action_schemas/`` and ``stages/`` folders validates and runs."""

from __future__ import annotations

from pathlib import Path

import lera_flow
from lera_flow import resources
from lera_flow.cli import main
from lera_flow.pipeline.loader import load_pipeline


def project(root: Path) -> Path:
    """my_project/{pipelines,action_schemas}: the ra pipeline on a renamed copy of the tabletop schema."""
    (root / "pipelines").mkdir(parents=True)
    (root / "action_schemas").mkdir()
    schema = resources.find("action_schemas", "tabletop").read_text()
    assert schema.count("\nname: tabletop\n") == 1
    (root / "action_schemas" / "my_table.yaml").write_text(schema.replace("\nname: tabletop\n", "\nname: my_table\n"))
    pipeline = (resources.find("pipelines", "ra")).read_text().replace("action_schema: tabletop",
                                                                       "action_schema: my_table")
    assert "action_schema: my_table" in pipeline
    (root / "pipelines" / "mine.yaml").write_text(pipeline)
    return root / "pipelines" / "mine.yaml"


def test_the_sibling_schema_is_the_one_the_pipeline_runs_with(tmp_path: Path) -> None:
    path = project(tmp_path / "my_project")
    assert main(["validate", str(path)]) == 0
    loaded = load_pipeline(path, default_model="reference")
    assert loaded.action_schema.name == "my_table"
    plan = lera_flow.replan(
        instruction="put the cyan block in the red bowl", pipeline=str(path), model="reference",
        plan="locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()",
        failed_action="place('red bowl')",
        hints={"plan": ["locate('cyan block')", "pick('cyan block')", "locate('red bowl')", "place('red bowl')",
                        "done()"], "failure": "the block fell"},
    )
    assert str(plan).startswith("locate('cyan block')")


def test_a_run_with_the_sibling_schema_set_runs(tmp_path: Path) -> None:
    path = project(tmp_path / "my_project")
    code = main(["run", "--env", "tabletop", "--pipeline", str(path), "--model", "reference", "--tasks", "1",
                 "--runs", "2", "--jobs", "1", "--set", "action_schema=my_table", "--env-opt",
                 "drop_probability=1", "--cache-mode", "off", "--no-progress", "--out", str(tmp_path / "r")])
    assert code == 0
    text = (tmp_path / "r" / "run.json").read_text()
    assert '"action_schema": "my_table"' in text
