"""What a pipeline's ``inputs`` wiring means: references, kind rules, variables.

A wire is ``input.<name>`` (an agent value, see ``AGENT_INPUTS``) or
``<stage>.output``. ``accepts`` says which value kinds a slot takes: a slot
takes its own kind, and a ``text`` slot also takes a plan or an action (it is
rendered with ``str()``); nothing else converts (free text is not a plan, an
image never goes into text). ``stage_variables`` builds a stage's template
variables from agent values and earlier outputs, for the runner.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, Mapping

from lera_flow.pipeline.pipeline_spec import AGENT_INPUTS, ResolvedStage
from lera_flow.stages.stage_spec import InputKind

INPUT_PREFIX = "input."
OUTPUT_SUFFIX = ".output"

_ACCEPTS: dict[str, frozenset[str]] = {
    "text": frozenset({"text", "plan", "action"}),
    "plan": frozenset({"plan"}),
    "action": frozenset({"action"}),
    "image": frozenset({"image"}),
    "images": frozenset({"images"}),
}


@dataclass(frozen=True)
class Ref:
    """A parsed wire: an agent input or a stage's output."""

    source: Literal["input", "stage"]
    name: str

    def __str__(self) -> str:
        return f"{INPUT_PREFIX}{self.name}" if self.source == "input" else f"{self.name}{OUTPUT_SUFFIX}"


def parse_ref(text: str) -> Ref | None:
    """``input.image`` / ``look.output`` -> ``Ref``; anything else -> None."""
    if text.startswith(INPUT_PREFIX) and len(text) > len(INPUT_PREFIX) and text.count(".") == 1:
        return Ref("input", text[len(INPUT_PREFIX):])
    if text.endswith(OUTPUT_SUFFIX) and text.count(".") == 1 and len(text) > len(OUTPUT_SUFFIX):
        return Ref("stage", text[: -len(OUTPUT_SUFFIX)])
    return None


def accepts(slot: InputKind, value: str) -> bool:
    """Whether a slot of kind ``slot`` may be wired to a value of kind ``value``."""
    return value in _ACCEPTS[slot]


def accepted_kinds(slot: InputKind) -> list[str]:
    return sorted(_ACCEPTS[slot])


def agent_kind(name: str) -> InputKind | None:
    return AGENT_INPUTS.get(name)


def stage_variables(
    stage: ResolvedStage, agent: Mapping[str, Any], outputs: Mapping[str, Any]
) -> dict[str, Any]:
    """Template variables for ``stage``: slot -> value, following its wiring.

    ``agent`` maps ``input.*`` names to values (see ``agent_values``);
    ``outputs`` maps stage ids already run to their outputs (text, or a
    ``Plan`` for plan stages). A missing or None value is left as None, which
    ``render_stage`` treats as absent (an error only for required slots).
    """
    variables: dict[str, Any] = {}
    for slot, wire in stage.node.inputs.items():
        ref = parse_ref(wire)
        if ref is None:  # the loader rejects these; keep the runner total
            continue
        source = agent if ref.source == "input" else outputs
        variables[slot] = source.get(ref.name)
    return variables


def agent_values(inputs: Any, **schema_texts: str | None) -> dict[str, Any]:
    """``input.*`` values from a ``ReplanInputs`` plus the texts rendered from the action schema.

    ``schema_texts`` are ``available_actions``, ``plus_actions``, ``action_calls``,
    ``key_facts``, ``failure_hints``, ``explain_failure_hints``, ``rules``,
    ``examples`` and ``format_examples``; one not
    given (or empty) is absent. An empty image history, observation or plan
    becomes None (absent); an empty executed-actions plan stays an empty
    ``Plan`` (templates test its length).
    """
    unknown = set(schema_texts) - set(AGENT_INPUTS)
    if unknown:
        raise TypeError(f"agent_values() got unknown schema texts {sorted(unknown)}")
    in_plan = inputs.executed_in_plan
    values: dict[str, Any] = {name: None for name in AGENT_INPUTS}
    values.update({name: text or None for name, text in schema_texts.items()})
    values.update({
        "instruction": inputs.instruction,
        "image": inputs.image,
        "images": tuple(inputs.images) or None,
        "observation": inputs.observation or None,
        "executed_actions": inputs.executed_actions,
        "executed_in_plan": inputs.executed_actions if in_plan is None else in_plan,
        "failed_action": inputs.failed_action,
        "remaining_plan": inputs.remaining_plan,
        "plan": inputs.plan,
    })
    return values
