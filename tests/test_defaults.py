"""One default each for the model, the pipeline, the cache, calls in flight and the failed action's name:
the CLI, the Python API and the service read ``lera_flow.defaults`` and agree with it."""

from __future__ import annotations

import argparse
import inspect
from pathlib import Path

import pytest

from lera_flow import defaults
from lera_flow.cli import build_parser, model_default
from lera_flow.evaluation.run_spec import RunSpec
from lera_flow.pipeline.api import replan, replan_result
from lera_flow.router.provider_limits import ConcurrencyLimits
from lera_flow.router.settings import RouterSettings
from lera_flow.service.models import ReplanRequest
from lera_flow.service.settings import ServiceSettings
from tests.pipeline.test_runner import EXPECTED, HINTS

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
COMMANDS = {"replan": ["replan", "--instruction", "x", "--plan", PLAN], "run": ["run"], "serve": ["serve"],
            "show": ["show", "lera"]}


def _subparser(command: str) -> argparse.ArgumentParser:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[command]


def _flag(command: str, flag: str) -> argparse.Action:
    return next(a for a in _subparser(command)._actions if flag in a.option_strings)


def _cli_default(command: str, flag: str) -> object:
    action = _flag(command, flag)
    return model_default(action) if hasattr(action, "model_default") else action.default


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_command_defaults_to_the_one_default_model(command: str) -> None:
    args = build_parser().parse_args(COMMANDS[command])
    assert args.model == ([defaults.DEFAULT_MODEL] if command == "run" else defaults.DEFAULT_MODEL)


def test_the_python_api_and_the_service_default_to_the_same_model() -> None:
    for function in (replan, replan_result):
        assert inspect.signature(function).parameters["model"].default == defaults.DEFAULT_MODEL
    assert ServiceSettings(trace_path=None).default_model == defaults.DEFAULT_MODEL
    assert RunSpec().models == [defaults.DEFAULT_MODEL]
    assert defaults.DEFAULT_MODEL == "reference"  # offline: the first command needs no key


def test_a_changed_default_reaches_the_cli_and_the_service(monkeypatch: pytest.MonkeyPatch) -> None:
    """Read at build time, not copied: a second literal anywhere would keep the old value."""
    monkeypatch.setattr(defaults, "DEFAULT_MODEL", "openai/changed")
    monkeypatch.setattr(defaults, "DEFAULT_PIPELINE", "ra")
    for command in ("replan", "serve", "show"):
        assert build_parser().parse_args(COMMANDS[command]).model == "openai/changed"
    run = build_parser().parse_args(["run"])
    assert (run.model, run.pipeline) == (["openai/changed"], ["ra"])
    service = ServiceSettings(trace_path=None)
    assert (service.default_model, service.default_pipeline) == ("openai/changed", "ra")
    assert (RunSpec().models, RunSpec().pipelines) == (["openai/changed"], ["ra"])


@pytest.mark.parametrize("variable", [None, "replay"])
def test_one_cache_mode_for_cli_api_and_service(variable: str | None, monkeypatch: pytest.MonkeyPatch) -> None:
    if variable is None:
        monkeypatch.delenv(defaults.CACHE_MODE_VARIABLE, raising=False)
    else:
        monkeypatch.setenv(defaults.CACHE_MODE_VARIABLE, variable)
    expected = variable or defaults.CACHE_MODE
    assert defaults.cache_mode() == expected
    for command in ("replan", "run", "serve"):
        assert _cli_default(command, "--cache-mode") == expected
    assert RouterSettings().cache_mode == expected
    assert ServiceSettings(trace_path=None).router.cache_mode == expected
    assert inspect.signature(replan).parameters["cache_mode"].default is None  # None: the router's default


def test_the_python_api_records_by_default_as_the_cli_does(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.delenv(defaults.CACHE_MODE_VARIABLE, raising=False)
    monkeypatch.setenv(defaults.CACHE_DIR_VARIABLE, str(tmp_path / "cache"))
    first = replan_result(instruction="put the cyan block in the red bowl", plan=PLAN, pipeline="ra",
                          failed_action="place('red bowl')", hints=HINTS)
    again = replan_result(instruction="put the cyan block in the red bowl", plan=PLAN, pipeline="ra",
                          failed_action="place('red bowl')", hints=HINTS)
    assert first.plan == again.plan == EXPECTED
    assert [s.cache_hit for s in first.stages] == [False] and [s.cache_hit for s in again.stages] == [True]
    assert (tmp_path / "cache").is_dir()


def test_one_number_of_calls_in_flight() -> None:
    for command in ("replan", "run", "serve"):
        assert _cli_default(command, "--max-concurrency") == defaults.MAX_CONCURRENCY
    assert RouterSettings().max_concurrency == defaults.MAX_CONCURRENCY
    assert ConcurrencyLimits().max_concurrency == defaults.MAX_CONCURRENCY
    service = ServiceSettings(trace_path=None)
    assert service.router.max_concurrency == service.max_in_flight == defaults.MAX_CONCURRENCY


def test_one_default_pipeline() -> None:
    for command in ("replan", "serve"):
        assert build_parser().parse_args(COMMANDS[command]).pipeline == defaults.DEFAULT_PIPELINE
    assert build_parser().parse_args(["run"]).pipeline == [defaults.DEFAULT_PIPELINE]
    for function in (replan, replan_result):
        assert inspect.signature(function).parameters["pipeline"].default == defaults.DEFAULT_PIPELINE
    assert ServiceSettings(trace_path=None).default_pipeline == defaults.DEFAULT_PIPELINE
    assert RunSpec().pipelines == [defaults.DEFAULT_PIPELINE]


def test_the_failed_action_has_one_name() -> None:
    action = _flag("replan", defaults.FAILED_ACTION_FLAG)
    assert action.dest == defaults.FAILED_ACTION and action.option_strings[0] == "--failed-action"
    assert defaults.FAILED_ACTION in inspect.signature(replan).parameters
    assert defaults.FAILED_ACTION in inspect.signature(replan_result).parameters
    assert defaults.FAILED_ACTION in ReplanRequest.model_fields


def test_the_cli_offers_the_cache_modes_the_cache_knows() -> None:
    from lera_flow.cache.modes import CACHE_MODES
    from lera_flow.cli import CACHE_MODES as OFFERED

    assert OFFERED == CACHE_MODES and defaults.CACHE_MODE in CACHE_MODES
    assert _flag("run", "--cache-mode").choices == CACHE_MODES


def test_the_services_replans_in_flight_follow_its_router() -> None:
    assert ServiceSettings(trace_path=None, router=RouterSettings(max_concurrency=3)).max_in_flight == 3
    assert ServiceSettings(trace_path=None, router={"max_concurrency": 5}).max_in_flight == 5
    given = ServiceSettings(trace_path=None, max_in_flight=2, router=RouterSettings(max_concurrency=3))
    assert given.max_in_flight == 2
