"""Property tests (hypothesis) for plan text: render/parse round trips, surface forms, robustness, validation."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lera_flow.action_schemas.parser import MAX_TEXT_CHARS, parse_plan
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.render import render_plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.action_schemas.validator import validate_plan
from lera_flow.errors import PlanError
from tests.strategies import (
    LIST_FORMATS,
    SURFACE_FORMATS,
    TABLETOP,
    ground_truth_plans,
    model_outputs,
    list_text,
    non_action_entries,
    parseable_plans,
    plans_with_a_non_action_entry,
    script_text,
    surface_forms,
    surface_text,
    tricky_vocabularies,
    valid_plans,
    vocabularies,
)

FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(parseable_plans())
def test_parse_of_render_is_identity(case: tuple[tuple[str, ...], Plan]) -> None:
    objects, plan = case
    assert parse_plan(render_plan(plan), TABLETOP, objects) == plan


@FAST
@given(st.data())
def test_round_trip_with_quotes_commas_and_unicode_in_names(data: st.DataObject) -> None:
    objects = data.draw(tricky_vocabularies())
    _, plan = data.draw(parseable_plans(objects))
    text = render_plan(plan)
    assert parse_plan(text, TABLETOP, objects) == plan
    assert parse_plan(f"Here is the plan:\n```python\n{text}\n```\nDone thinking.", TABLETOP, objects) == plan


@pytest.mark.parametrize("fmt", SURFACE_FORMATS)
@settings(max_examples=40, deadline=None)
@given(case=parseable_plans())
def test_every_surface_format_parses_back(fmt: str, case: tuple[tuple[str, ...], Plan]) -> None:
    objects, plan = case
    assert parse_plan(surface_text(plan, fmt), TABLETOP, objects) == plan


@FAST
@given(st.data())
def test_surface_forms_with_fences_and_prose_parse_back(data: st.DataObject) -> None:
    objects, plan = data.draw(parseable_plans())
    text = data.draw(surface_forms(plan))
    assert parse_plan(text, TABLETOP, objects) == plan


@settings(max_examples=250, deadline=None)
@given(text=model_outputs(), objects=vocabularies())
def test_arbitrary_text_gives_a_plan_or_a_plan_error(text: str, objects: tuple[str, ...]) -> None:
    try:
        plan = parse_plan(text, TABLETOP, objects)
    except PlanError as exc:
        assert exc.reason
        assert exc.step is None or exc.step >= 0
    else:
        assert isinstance(plan, Plan) and len(plan) >= 1
        assert all(a.name in TABLETOP.actions for a in plan)
        assert all(arg in objects for a in plan for arg in a.args)


@settings(max_examples=10, deadline=None)
@given(text=model_outputs().filter(bool), size=st.integers(100_000, MAX_TEXT_CHARS + 1_000))
def test_huge_generated_text_gives_a_plan_or_a_plan_error(text: str, size: int) -> None:
    huge = (text * (size // len(text) + 1))[:size]
    try:
        parse_plan(huge, TABLETOP, ["red bowl", "cyan block"])
    except PlanError as exc:
        assert exc.reason


@pytest.mark.parametrize("size", [MAX_TEXT_CHARS, MAX_TEXT_CHARS + 1, 200_000])
def test_huge_random_text_gives_a_plan_or_a_plan_error(size: int) -> None:
    rng = random.Random(size)
    pieces = ["locate('red bowl'), ", "(", "[", "{\"action\": ", "'", "\n", "pick(", "word ", "é", "```"]
    text = "".join(rng.choice(pieces) for _ in range(size // 4))[:size].ljust(size, " ")
    try:
        parse_plan(text, TABLETOP, ["red bowl", "cyan block"])
    except PlanError as exc:
        if size > MAX_TEXT_CHARS:
            assert "too long" in exc.reason


@FAST
@given(ground_truth_plans())
def test_validator_accepts_every_ground_truth_plan(case) -> None:  # type: ignore[no-untyped-def]
    scene, plan = case
    assert validate_plan(plan, TABLETOP) == []
    assert parse_plan(render_plan(plan), TABLETOP, scene.objects) == plan


@FAST
@given(valid_plans())
def test_validator_accepts_every_rule_abiding_plan(case: tuple[tuple[str, ...], Plan]) -> None:
    _, plan = case
    assert validate_plan(plan, TABLETOP) == []


def _rules(plan: Plan, **state) -> list[tuple[int, str, str | None]]:  # type: ignore[no-untyped-def]
    return [(v.step, v.rule, v.predicate) for v in validate_plan(plan, TABLETOP, **state)]


@FAST
@given(ground_truth_plans(), st.data())
def test_validator_finds_a_removed_locate(case, data: st.DataObject) -> None:  # type: ignore[no-untyped-def]
    _, plan = case
    # the locate before each pick is the block's first since it last moved
    locates = [i for i, a in enumerate(plan) if a.name == "locate" and plan[i + 1].name == "pick"]
    drop = data.draw(st.sampled_from(locates))
    broken = Plan.of([a for i, a in enumerate(plan) if i != drop])
    assert (drop, "precondition", "located(obj)") in _rules(broken)
    assert [v.rule for v in validate_plan(broken, TABLETOP)] == ["precondition"]


@FAST
@given(ground_truth_plans(), st.data())
def test_validator_finds_a_double_pick(case, data: st.DataObject) -> None:  # type: ignore[no-untyped-def]
    scene, plan = case
    picks = [i for i, a in enumerate(plan) if a.name == "pick"]
    at = data.draw(st.sampled_from(picks))
    other = data.draw(st.sampled_from(scene.blocks))
    broken = Plan.of([*plan[: at + 1], Action.of("locate", other), Action.of("pick", other), *plan[at + 1 :]])
    assert (at + 2, "precondition", "hand_empty") in _rules(broken)


@FAST
@given(ground_truth_plans(), st.data())
def test_validator_finds_a_place_with_an_empty_gripper(case, data: st.DataObject) -> None:  # type: ignore[no-untyped-def]
    _, plan = case
    picks = [i for i, a in enumerate(plan) if a.name == "pick"]
    at = data.draw(st.sampled_from(picks))
    broken = Plan.of([a for i, a in enumerate(plan) if i != at])
    assert (at + 1, "precondition", "holding(?held)") in _rules(broken)


VIRTUALHOME = load_action_schema(Path(__file__).parent / "data" / "virtualhome_like.yaml")
_VH_CLASSES = ("salmon", "apple", "plate", "microwave", "fridge", "cabinet", "kitchen", "tv", "stove")


@st.composite
def _virtualhome_plans(draw: st.DrawFn) -> tuple[tuple[str, ...], Plan]:
    ids = draw(st.lists(st.integers(1, 999), min_size=3, max_size=6, unique=True))
    objects = tuple(f"{draw(st.sampled_from(_VH_CLASSES))} ({i})" for i in ids)
    steps = []
    for _ in range(draw(st.integers(1, 8))):
        name = draw(st.sampled_from(sorted(VIRTUALHOME.actions)))
        arity = len(VIRTUALHOME.actions[name].args)
        steps.append(Action(name=name, args=tuple(draw(st.sampled_from(objects)) for _ in range(arity))))
    return objects, Plan.of(steps)


@FAST
@given(_virtualhome_plans(), st.sampled_from(["script", "canonical"]))
def test_virtualhome_script_style_round_trips(case: tuple[tuple[str, ...], Plan], fmt: str) -> None:
    objects, plan = case
    text = script_text(plan) if fmt == "script" else render_plan(plan)
    assert parse_plan(text, VIRTUALHOME, objects) == plan


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_a_non_action_entry_in_the_list_is_an_error_never_a_shorter_plan(data: st.DataObject) -> None:
    objects, plan = data.draw(parseable_plans())
    text, at = data.draw(plans_with_a_non_action_entry(plan))
    with pytest.raises(PlanError) as info:
        parse_plan(text, TABLETOP, objects)
    assert info.value.step == at, text


@FAST
@given(st.data())
def test_the_same_lists_without_the_entry_parse_back(data: st.DataObject) -> None:
    objects, plan = data.draw(parseable_plans())
    fmt = data.draw(st.sampled_from(LIST_FORMATS))
    assert parse_plan(list_text(plan, fmt), TABLETOP, objects) == plan


@FAST
@given(_virtualhome_plans(), st.data())
def test_a_non_action_line_between_script_lines_is_an_error(case: tuple[tuple[str, ...], Plan], data: st.DataObject) -> None:
    objects, plan = case
    lines = script_text(plan).splitlines()
    if len(lines) < 2:
        return
    at = data.draw(st.integers(1, len(lines) - 1))
    junk = data.draw(non_action_entries())
    text = "\n".join(lines[:at] + [junk] + lines[at:])
    with pytest.raises(PlanError) as info:
        parse_plan(text, VIRTUALHOME, objects)
    assert info.value.step == at, text
