"""The texts pipeline prompts read from an action schema (``input.available_actions`` and kin).

``prompt_texts`` renders them all once per loaded pipeline; the worked examples
and example answers go through the plan parser and renderer, so they are
written in the exact format a model's answer is read in.
"""

from __future__ import annotations

from typing import Iterable

from lera_flow.action_schemas.action_schema import ActionSchema
from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.render import render_plan


def prompt_texts(schema: ActionSchema) -> dict[str, str]:
    """``available_actions`` (``plus_actions``: with the *-plus descriptions), ``key_facts``,
    ``examples``, ``failure_hints`` (``explain_failure_hints``: with the Explain stage's
    addition), ``rules`` and ``format_examples`` (``action_calls`` depends on the episode:
    ``action_schemas.calls``)."""
    return {
        "available_actions": render_available_actions(schema),
        "plus_actions": render_available_actions(schema, plus=True),
        "key_facts": bullets(schema.key_facts),
        "examples": render_examples(schema),
        "failure_hints": bullets(schema.failure_hints),
        "explain_failure_hints": bullets(schema.failure_hints + schema.explain_hints),
        "rules": bullets(schema.rules),
        "format_examples": render_format_examples(schema),
    }


def bullets(lines: Iterable[str]) -> str:
    return "\n".join(f"- {' '.join(line.split())}" for line in lines)


def render_available_actions(schema: ActionSchema, *, plus: bool = False) -> str:
    """One line per action: ``- pick(obj: block): description`` (aliases are input-only);
    with ``plus``, an action's ``plus_description`` where it has one."""
    lines = []
    for name, spec in schema.actions.items():
        text = (spec.plus_description if plus else "") or spec.description
        lines.append(f"- {spec.signature(name)}: {' '.join(text.split())}")
    return "\n".join(lines)


def render_format_examples(schema: ActionSchema) -> str:
    """What an answer looks like, one plan per line: the schema's ``answer_examples``, or
    (a schema without them) its worked examples' new plans."""
    if schema.answer_examples:
        return "\n".join(render_plan(parse_plan(a.plan, schema, a.objects)) for a in schema.answer_examples)
    return "\n".join(render_plan(parse_plan(ex.new_plan, schema, ex.objects)) for ex in schema.examples)


def render_examples(schema: ActionSchema) -> str:
    """The few-shot examples, plans in the canonical ``render_plan`` format."""
    blocks = []
    for number, ex in enumerate(schema.examples, start=1):
        old = render_plan(parse_plan(ex.old_plan, schema, ex.objects, require_end=False))
        new = render_plan(parse_plan(ex.new_plan, schema, ex.objects))
        lines = [
            f"Example {number}:",
            f"Instruction: {ex.instruction}",
            f"Old plan: {old}",
            f"Failure: {ex.failure}",
        ]
        if ex.explanation:
            lines.append(f"Explanation: {' '.join(ex.explanation.split())}")
        lines.append(f"New plan: {new}")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)
