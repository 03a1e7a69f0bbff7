"""``find_named``: a thing by name, or an error with the choices and a did-you-mean."""

from __future__ import annotations

import pytest

from lera_flow.errors import PipelineError, SourceLocation, UsageError
from lera_flow.lookup import closest, find_named, not_found

FRUIT = {"apple": 1, "banana": 2, "cherry": 3}


def test_closest_suggests_only_a_close_word() -> None:
    assert closest("explian", ["look", "explain"]) == "explain"
    assert closest("zzz", ["look", "explain"]) is None


def test_a_known_name_is_found() -> None:
    assert find_named("fruit", "banana", FRUIT) == 2


def test_an_unknown_name_lists_the_choices_and_the_closest() -> None:
    with pytest.raises(UsageError) as info:
        find_named("fruit", "bananna", FRUIT)
    assert str(info.value) == "unknown fruit 'bananna' (fruits: apple, banana, cherry); did you mean 'banana'?"


def test_no_suggestion_when_nothing_is_close() -> None:
    with pytest.raises(UsageError) as info:
        find_named("fruit", "zzz", FRUIT, problem="the bowl has no fruit 'zzz'")
    assert str(info.value) == "the bowl has no fruit 'zzz' (fruits: apple, banana, cherry)"


def test_a_config_error_gets_expected_suggestion_and_location() -> None:
    error = not_found("pipeline", "my/lerra.yaml", ["era", "lera"], PipelineError, near="lerra",
                      location=SourceLocation("p.yaml", 3, 7))
    assert isinstance(error, PipelineError)
    assert (error.expected, error.suggestion) == ("one of era, lera", "lera")
    assert str(error) == "p.yaml:3:7: no pipeline named 'my/lerra.yaml' (expected one of era, lera). Did you mean 'lera'?"


def test_no_choices_says_so() -> None:
    assert str(not_found("schema", "x", [], PipelineError)) == "no schema named 'x' (expected one of (none found))"
    assert str(not_found("option", "x", [])) == "unknown option 'x' (options: none)"
