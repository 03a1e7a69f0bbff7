"""run.json: the resume check names the field that differs."""

from __future__ import annotations

import pytest

from lera_flow.errors import RunConfigMismatch
from lera_flow.evaluation.config import (
    Experiment, RunConfig, check_same_experiment, load_run_config, write_run_config,
)


def config(**changes) -> RunConfig:
    exp = dict(env="tabletop", pipelines=["none", "lera"], models=["reference"], tasks=[1, 2], runs=3,
               resolved_pipelines={"lera @ reference": {"stages": [{"id": "look", "template_hash": "a"}]}})
    exp.update(changes)
    return RunConfig(experiment=Experiment(**exp), execution={"jobs": 1})


def test_same_experiment_passes_even_with_other_execution(tmp_path) -> None:
    write_run_config(tmp_path, config())
    old = load_run_config(tmp_path)
    new = config().model_copy(update={"execution": {"jobs": 4}})
    check_same_experiment(old, new, str(tmp_path))


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"runs": 4}, "experiment.runs"),
        ({"agent_options": {"checker_flip_p": 0.1}}, "experiment.agent_options.checker_flip_p"),
        ({"models": ["openai/gpt-4o"]}, "experiment.models"),
        ({"resolved_pipelines": {"lera @ reference": {"stages": [{"id": "look", "template_hash": "b"}]}}},
         "experiment.resolved_pipelines.lera @ reference.stages"),
    ],
)
def test_different_experiment_is_refused_naming_the_field(tmp_path, change, field) -> None:
    with pytest.raises(RunConfigMismatch, match=field.replace(".", r"\.")):
        check_same_experiment(config(), config(**change), str(tmp_path))
