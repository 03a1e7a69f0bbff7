"""Checker semantics: on a bowl means inside it, on a block means stacked on it."""

from __future__ import annotations

from lera_flow.envs.tabletop.checker import on_block, on_bowl, on_top

BOWL = (0.45, 0.0, 0.0)
ON_TABLE = 0.02  # a cube's centre height on the table
ON_FLOOR = 0.008 + 0.02  # on the bowl's floor disc


def test_cube_inside_bowl_is_on_it() -> None:
    assert on_bowl((0.46, 0.01, ON_FLOOR), BOWL)


def test_cube_beside_bowl_on_table_is_not_in_it() -> None:
    assert not on_bowl((0.45 + 0.09, 0.0, ON_TABLE), BOWL)
    # even horizontally close (e.g. leaning at the rim): on the table is never "in"
    assert not on_bowl((0.45 + 0.05, 0.0, ON_TABLE), BOWL)


def test_cube_above_bowl_but_off_centre_is_not_in_it() -> None:
    assert not on_bowl((0.45 + 0.065, 0.0, ON_FLOOR), BOWL)


def test_block_stacked_on_a_block_inside_the_bowl_counts_as_on_the_bowl() -> None:
    lower = (0.45, 0.0, ON_FLOOR)
    upper = (0.452, 0.001, ON_FLOOR + 0.04)
    assert on_bowl(upper, BOWL)
    assert on_block(upper, lower)
    assert on_top(upper, BOWL, "bowl")


def test_block_on_block_needs_height_and_alignment() -> None:
    base = (0.4, 0.1, ON_TABLE)
    assert on_block((0.41, 0.1, ON_TABLE + 0.04), base)
    assert not on_block((0.4 + 0.045, 0.1, ON_TABLE + 0.04), base)  # too far sideways
    assert not on_block((0.4 + 0.03, 0.1, ON_TABLE + 0.01), base)  # leaning, not on top
    assert not on_block((0.4 + 0.05, 0.1, ON_TABLE), base)  # side by side
    assert not on_top((0.4 + 0.05, 0.1, ON_TABLE), base, "block")
