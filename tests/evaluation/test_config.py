"""run.json: the RunSpec round-trips; the resume check names the field that differs; no key is stored."""

from __future__ import annotations

import json

import pytest

from lera_flow.agent.options import AgentOptions
from lera_flow.errors import RunConfigMismatch, UserError
from lera_flow.evaluation.config import RunConfig, check_same_experiment, load_run_config, write_run_config
from lera_flow.evaluation.run_spec import RunSpec


def config(spec: dict | None = None, **changes) -> RunConfig:  # type: ignore[type-arg]
    values = dict(env="tabletop", pipelines=["none", "lera"], models=["reference"], jobs=1)
    values.update(spec or {})
    base = dict(spec=RunSpec(**values), tasks=[1, 2], runs=3,
                resolved_pipelines={"lera @ reference": {"stages": [{"id": "look", "template_hash": "a"}]}})
    base.update(changes)
    return RunConfig(**base)


def test_same_experiment_passes_even_with_other_execution(tmp_path) -> None:
    write_run_config(tmp_path, config())
    old = load_run_config(tmp_path)
    assert old == config()  # the spec round-trips through run.json
    new = config({"jobs": 4, "executor": "ray", "router": {"max_concurrency": 32, "timeout_s": 5}})
    check_same_experiment(old, new, str(tmp_path))


@pytest.mark.parametrize(
    ("spec", "change", "field"),
    [
        ({}, {"runs": 4}, "experiment.runs"),
        ({"agent": AgentOptions(checker_flip_p=0.1)}, {}, "experiment.agent.checker_flip_p"),
        ({"env_options": {"drop_places": 1}}, {}, "experiment.env_options.drop_places"),
        ({"models": ["openai/gpt-4o"]}, {}, "experiment.models"),
        ({}, {"resolved_pipelines": {"lera @ reference": {"stages": [{"id": "look", "template_hash": "b"}]}}},
         "experiment.resolved_pipelines.lera @ reference.stages"),
    ],
)
def test_different_experiment_is_refused_naming_the_field(tmp_path, spec, change, field) -> None:
    with pytest.raises(RunConfigMismatch, match=field.replace(".", r"\.")):
        check_same_experiment(config(), config(spec, **change), str(tmp_path))


def test_run_json_holds_no_key_and_no_url_credentials(tmp_path) -> None:
    secret = "sk-RUNJSON-0123456789"
    write_run_config(tmp_path, config({"router": {"api_key": secret, "api_base": "http://u:pw123456@h:1/v1?key=abc"}}))
    text = (tmp_path / "run.json").read_text()
    assert secret not in text and "pw123456" not in text and "key=abc" not in text
    assert json.loads(text)["spec"]["router"]["api_base"] == "http://h:1/v1"


def test_an_older_run_json_is_refused_for_resume_with_advice(tmp_path) -> None:
    (tmp_path / "run.json").write_text(json.dumps({"version": 1, "experiment": {}}))
    with pytest.raises(UserError, match="older lera-flow"):
        load_run_config(tmp_path)
