"""The vote: majority over canonical plans (ties to the first drawn), validity from the believed state."""

from __future__ import annotations

from hypothesis import given, strategies as st

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.pipeline.voting import believed_prefix, choose, violations_after

SCHEMA = load_action_schema("tabletop")
RIGHT = Plan.of([Action.of("locate", "cyan block"), Action.of("pick", "cyan block"),
                 Action.of("locate", "red bowl"), Action.of("place", "red bowl"), Action.of("done")])
STILL_HOLDING = Plan.of([Action.of("place", "red bowl"), Action.of("done")])
STALE_PICK = Plan.of([Action.of("pick", "cyan block"), Action.of("locate", "red bowl"),
                      Action.of("place", "red bowl"), Action.of("done")])
DROPPED = believed_prefix(Plan.of(RIGHT.actions[:3]), RIGHT[3])  # the cyan block slipped on the way


def test_majority_takes_the_most_frequent_plan() -> None:
    plans = [STILL_HOLDING, RIGHT, STALE_PICK, RIGHT, None]
    assert choose("majority", plans, [None] * 5) == (1, False)


def test_a_tie_goes_to_the_first_drawn() -> None:
    assert choose("majority", [STALE_PICK, RIGHT, RIGHT, STALE_PICK], [None] * 4) == (0, False)
    assert choose("majority", [None, RIGHT, STALE_PICK], [None] * 3) == (1, False)


def test_no_parsed_plan_chooses_nothing() -> None:
    assert choose("majority", [None, None], [None, None]) == (None, False)
    assert choose("first_valid", [None], [None]) == (None, False)


def test_first_valid_and_majority_valid_skip_invalid_plans() -> None:
    plans = [STILL_HOLDING, STILL_HOLDING, RIGHT, STALE_PICK]
    valid = [False, False, True, False]
    assert choose("majority", plans, valid) == (0, False)
    assert choose("first_valid", plans, valid) == (2, False)
    assert choose("majority_valid", plans, valid) == (2, False)


def test_without_a_valid_plan_the_valid_rules_fall_back_to_every_parsed_plan() -> None:
    plans = [STALE_PICK, STILL_HOLDING, STILL_HOLDING]
    assert choose("first_valid", plans, [False] * 3) == (0, True)
    assert choose("majority_valid", plans, [False] * 3) == (1, True)


def test_validity_is_checked_from_the_state_after_the_failed_action() -> None:
    assert violations_after(RIGHT, DROPPED, SCHEMA) == ()
    holding = violations_after(STILL_HOLDING, DROPPED, SCHEMA)
    assert holding and holding[0].startswith("step 1 ")  # numbered within the new plan
    stale = violations_after(STALE_PICK, DROPPED, SCHEMA)
    assert stale and "locate('cyan block')" in stale[0]


@given(st.lists(st.sampled_from([RIGHT, STILL_HOLDING, STALE_PICK, None]), min_size=1, max_size=9))
def test_the_majority_plan_is_never_outnumbered_and_is_its_first_occurrence(plans: list) -> None:  # type: ignore[type-arg]
    chosen, _ = choose("majority", plans, [None] * len(plans))
    parsed = [p for p in plans if p is not None]
    if not parsed:
        assert chosen is None
        return
    assert chosen is not None
    winner = plans[chosen]
    assert all(parsed.count(winner) >= parsed.count(p) for p in parsed)
    assert plans.index(winner) == chosen
    assert not any(parsed.count(p) == parsed.count(winner) and plans.index(p) < chosen for p in parsed)
