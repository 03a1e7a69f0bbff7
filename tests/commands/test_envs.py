"""``lera-flow envs``: every environment with its options, and the agent options."""

from __future__ import annotations

import json

from lera_flow.agent.options import AgentOptions
from lera_flow.cli import main
from lera_flow.envs.tabletop.options import TabletopOptions


def test_text_listing_names_every_option(capsys) -> None:
    assert main(["envs"]) == 0
    out = capsys.readouterr().out
    for name in TabletopOptions.model_fields:
        assert f"--env-opt {name}" in out
    for name in AgentOptions.model_fields:
        assert f"--agent-opt {name}" in out
    assert "virtualhome" in out


def test_json_listing_matches_the_models(capsys) -> None:
    assert main(["envs", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    tabletop = next(e for e in data["environments"] if e["name"] == "tabletop")
    assert {o["name"] for o in tabletop["options"]} == set(TabletopOptions.model_fields)
    assert {o["name"] for o in data["agent_options"]} == set(AgentOptions.model_fields)


def test_run_refuses_a_misspelled_env_option_before_anything_runs(tmp_path, capsys) -> None:
    out = tmp_path / "r"
    code = main(["run", "--env", "tabletop", "--env-opt", "drop_probablity=1", "--out", str(out)])
    assert code == 2
    assert "did you mean 'drop_probability'" in capsys.readouterr().err
    assert not out.exists()
