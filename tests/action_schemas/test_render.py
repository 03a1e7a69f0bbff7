"""The canonical Replan output format."""

from __future__ import annotations

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.render import render_action, render_plan
from lera_flow.action_schemas.schema_file import load_action_schema


def test_canonical_format_is_one_bracketed_line() -> None:
    plan = Plan.of([Action.of("pick", "cyan block"), Action.of("done")])
    assert render_plan(plan) == "[pick('cyan block'), done()]"
    assert render_action(Action.of("putin", "salmon (311)", "microwave (297)")) == "putin('salmon (311)', 'microwave (297)')"
    assert render_plan(Plan()) == "[]"


def test_quotes_and_backslashes_are_escaped_and_read_back() -> None:
    name = "o'neil’s \\ \"odd\", block"
    action = Action.of("pick", name)
    assert render_action(action) == "pick('o\\'neil\\’s \\\\ \"odd\", block')"
    schema = load_action_schema("tabletop")
    plan = Plan.of([action, Action.of("done")])
    assert parse_plan(render_plan(plan), schema, [name]) == plan
