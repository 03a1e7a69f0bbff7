"""``lera-flow pipelines``: shipped pipelines and those on the search path, broken ones flagged."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from lera_flow import resources
from lera_flow.cli import main


def test_lists_shipped_and_search_path_pipelines(tmp_path: Path, capsys) -> None:
    mine = tmp_path / "pipelines"
    mine.mkdir()
    shutil.copy(resources.find("pipelines", "lera"), mine / "my-lera.yaml")
    (mine / "broken.yaml").write_text("name: broken\nstages: {}\noutput: x.output\n")
    assert main(["pipelines", "--search-path", str(tmp_path), "--json"]) == 0
    entries = {e["name"]: e for e in json.loads(capsys.readouterr().out)}
    assert set(resources.available("pipelines")) <= set(entries)
    assert entries["lera"]["shipped"] and entries["lera"]["stages"] == ["look", "explain", "replan"]
    assert not entries["my-lera"]["shipped"] and entries["my-lera"]["error"] is None
    assert entries["broken"]["error"] and "no stages" in entries["broken"]["error"]
    assert main(["pipelines", "--search-path", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "BROKEN" in text and "my-lera" in text and "none" in text
