"""Object vocabularies: canonical names, surface names, and which names are allowed."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.vocabulary import ObjectTable, object_name_problem
from lera_flow.errors import UsageError


def test_lookup_forgives_case_spacing_and_articles() -> None:
    table = ObjectTable(["cyan block", "microwave (297)"])
    assert table.resolve("Cyan  Block") == "cyan block"
    assert table.resolve("the cyan block") == "cyan block"
    assert table.resolve("microwave(297)") == "microwave (297)"
    with pytest.raises(ValueError, match="did you mean 'cyan block'"):
        table.resolve("cyan blocks")


def test_exact_case_wins_and_case_collisions_are_ambiguous() -> None:
    table = ObjectTable({"Apple": "apple (1)", "apple": "apple (2)"})
    assert table.resolve("apple") == "apple (2)"
    with pytest.raises(ValueError, match="ambiguous"):
        table.resolve("APPLE")


@pytest.mark.parametrize("name", ["", " x", "a  b", "a\tb", "a\nb", "a\u200bb", "'quoted'", "x" * 121, "a```b", "(" * 9])
def test_names_that_could_not_round_trip_are_refused(name: str) -> None:
    assert object_name_problem(name) is not None
    with pytest.raises(UsageError):
        ObjectTable([name])


@pytest.mark.parametrize("name", ["cyan block", "o'neil block", "microwave (297)", "bloc «é», [x]", "Жёлтый куб"])
def test_ordinary_and_tricky_names_are_allowed(name: str) -> None:
    assert object_name_problem(name) is None
