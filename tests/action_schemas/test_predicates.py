"""The predicate mini-language of action schemas."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.predicates import parse_fact, parse_literal, show_fact


def test_literal_forms() -> None:
    lit = parse_literal("not on(?x, target)", ["target"])
    assert lit.negated and lit.name == "on" and [t.kind for t in lit.terms] == ["var", "param"]
    assert str(lit) == "not on(?x, target)"
    assert str(parse_literal("hand_empty")) == "hand_empty"
    assert str(parse_literal("near( * )")) == "near(*)"
    assert parse_literal("at(obj, 'table')", ["obj"]).ground({"obj": "cup"}) == ("at", "cup", "table")


def test_matching_binds_variables() -> None:
    lit = parse_literal("holding(?held)")
    assert lit.matches(("holding", "cyan block"), {}) == {"held": "cyan block"}
    assert lit.matches(("located", "cyan block"), {}) is None
    assert parse_literal("on(obj, *)", ["obj"]).matches(("on", "a", "b"), {"obj": "a"}) == {"obj": "a"}


@pytest.mark.parametrize("text", ["Located(obj)", "located(obj", "located(obj))", "not", "a b", "located(obj,)"])
def test_bad_literals_are_rejected(text: str) -> None:
    with pytest.raises(ValueError):
        parse_literal(text, ["obj"])


def test_facts_round_trip() -> None:
    fact = parse_fact("closed('microwave (297)')")
    assert fact == ("closed", "microwave (297)")
    assert parse_fact(show_fact(("on", "o'neil block", "red bowl"))) == ("on", "o'neil block", "red bowl")
    with pytest.raises(ValueError):
        parse_fact("holding(obj)")


def test_conjunctions_split_on_commas_outside_brackets_and_quotes() -> None:
    from lera_flow.action_schemas.predicates import parse_conjunction, split_conjunction

    assert split_conjunction("close(?y), near(?y, x), has(x, 'A, B')") == ["close(?y)", "near(?y, x)", "has(x, 'A, B')"]
    literals = parse_conjunction("close(?y), not on(x, ?y)", ["x"])
    assert [str(l) for l in literals] == ["close(?y)", "not on(x, ?y)"]
    with pytest.raises(ValueError):
        parse_conjunction("close(x),, near(x, x)", ["x"])


def test_effects_may_carry_a_for_condition() -> None:
    from lera_flow.action_schemas.predicates import parse_effect

    effect = parse_effect("close(?x) for inside(?x, obj), has(obj, 'CAN_OPEN')", ["obj"])
    assert str(effect.literal) == "close(?x)"
    assert [str(c) for c in effect.condition] == ["inside(?x, obj)", "has(obj, 'CAN_OPEN')"]
    assert str(effect) == "close(?x) for inside(?x, obj), has(obj, 'CAN_OPEN')"
    assert parse_effect("open(obj)", ["obj"]).condition == ()
