"""The texts pipeline prompts read from an action schema (``input.available_actions`` and kin).

``prompt_texts`` renders them all once per loaded pipeline; the worked examples
and example answers go through the plan parser and renderer, so they are
written in the exact format a model's answer is read in.
"""

from __future__ import annotations

from typing import Iterable

from lera_flow.schemas.action_schema import ActionSchema
from lera_flow.schemas.parser import parse_plan
from lera_flow.schemas.render import render_plan


def prompt_texts(schema: ActionSchema) -> dict[str, str]:
    """``available_actions``, ``key_facts``, ``examples``, ``failure_hints``, ``rules`` and
    ``format_examples`` (``action_calls`` depends on the episode: ``schemas.calls``)."""
    return {
        "available_actions": render_available_actions(schema),
        "key_facts": bullets(schema.key_facts),
        "examples": render_examples(schema),
        "failure_hints": bullets(schema.failure_hints),
        "rules": bullets(schema.rules),
        "format_examples": render_format_examples(schema),
    }


def bullets(lines: Iterable[str]) -> str:
    return "\n".join(f"- {' '.join(line.split())}" for line in lines)


def render_available_actions(schema: ActionSchema) -> str:
    """One line per action: ``- pick(obj: block): description`` (aliases are input-only)."""
    return "\n".join(
        f"- {spec.signature(name)}: {' '.join(spec.description.split())}" for name, spec in schema.actions.items()
    )


def render_format_examples(schema: ActionSchema) -> str:
    """The examples' new plans alone, one per line: what an answer looks like."""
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
