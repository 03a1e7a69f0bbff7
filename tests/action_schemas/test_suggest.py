"""Did-you-mean for action names: only within a few edits, scaled to the word's length."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.suggest import close_match, edit_distance


@pytest.mark.parametrize(
    "a,b,distance",
    [("pick", "pikc", 1), ("turnto", "turn_on", 2), ("walk", "walk", 0), ("", "abc", 3), ("kitten", "sitting", 3)],
)
def test_edit_distance_counts_a_transposition_as_one_edit(a: str, b: str, distance: int) -> None:
    assert edit_distance(a, b, limit=5) == distance


def test_edit_distance_stops_early_above_the_limit() -> None:
    assert edit_distance("switchon", "walk", limit=2) == 3


@pytest.mark.parametrize(
    "word,choices,expected",
    [
        ("pikc", ["locate", "pick", "place"], "pick"),
        ("PLCAE", ["locate", "pick", "place"], "place"),
        ("turnto", ["walk", "switchon", "turn_on"], None),
        ("grasp", ["grab", "open"], None),
        ("switchonn", ["switchon", "switchoff"], "switchon"),
        ("putobjectback", ["putobjback", "putback"], "putobjback"),
    ],
)
def test_close_match_is_scaled_to_the_word(word: str, choices: list[str], expected: str | None) -> None:
    assert close_match(word, choices) == expected
