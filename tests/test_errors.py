"""The exception tree: one root, readable messages, no secrets."""

from __future__ import annotations

import pytest

from lera_flow import errors
from lera_flow.errors import ConfigError, LeraFlowError, SourceLocation


def test_every_error_class_derives_from_the_root() -> None:
    classes = [
        obj
        for obj in vars(errors).values()
        if isinstance(obj, type) and issubclass(obj, Exception) and obj.__module__ == errors.__name__
    ]
    assert len(classes) >= 15
    for cls in classes:
        assert issubclass(cls, LeraFlowError), cls


def test_config_error_message_has_location_expectation_and_suggestion() -> None:
    err = ConfigError(
        "unknown key 'stagse'",
        location=SourceLocation("lera.yaml", 3, 1),
        expected="one of name, description, stages, output",
        suggestion="stages",
    )
    assert str(err) == (
        "lera.yaml:3:1: unknown key 'stagse' (expected one of name, description, "
        "stages, output). Did you mean 'stages'?"
    )


def test_provider_error_says_provider_model_and_retry_hint() -> None:
    err = errors.RateLimitError("429 Too Many Requests", provider="openai", model="gpt-4o", retryable=True)
    assert "openai (gpt-4o)" in str(err)
    assert "a retry may help" in str(err)


@pytest.mark.parametrize("step,expected", [(None, "invalid plan: empty"), (2, "invalid plan: step 3: empty")])
def test_plan_error_counts_steps_from_one(step: int | None, expected: str) -> None:
    assert str(errors.PlanError("empty", step=step)) == expected


def test_cache_miss_names_stage_and_key() -> None:
    err = errors.CacheMiss(stage="look", key="ab12")
    assert "'look'" in str(err) and "ab12" in str(err)


@pytest.mark.parametrize(
    "error",
    [
        errors.CacheMiss(stage="look", key="ab12", model="openai/x"),
        errors.ConfigError("bad", location=SourceLocation("a.yaml", 1, 2), suggestion="b"),
        errors.TemplateError("missing variable 'x'", stage="look", template="look.j2", variable="x"),
        errors.PlanError("unknown action 'fly'", step=1, text="fly()"),
        errors.RateLimitError("429", provider="openai", model="gpt-4o", retryable=True),
    ],
)
def test_errors_survive_pickling_across_processes(error: LeraFlowError) -> None:
    import pickle

    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error)
    assert str(copy) == str(error)
    assert copy.__dict__ == error.__dict__
