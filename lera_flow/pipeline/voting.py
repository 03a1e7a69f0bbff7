"""Choose one plan among a stage's samples: ``majority``, ``first_valid``, ``majority_valid``.

Plans are compared as canonical action sequences (the parser has already
resolved aliases and object names). Validity is the action schema's symbolic
validator, run from the state the agent believes in at the replan. Drawing
the samples is ``lera_flow.pipeline.runner``; this module only counts.
"""

from __future__ import annotations

from collections import Counter
from typing import Literal, Sequence

from lera_flow.action_schemas.plan import Action, Plan

VoteRule = Literal["majority", "first_valid", "majority_valid"]
VOTE_RULES: tuple[str, ...] = ("majority", "first_valid", "majority_valid")


def believed_prefix(executed: Plan, failed: Action | None) -> Plan:
    """What the validator runs before a candidate plan: the executed actions, then the
    failed one as if the arm carried it out (a block that slipped is no longer held).

    This is the agent's belief, from the schema's ``initial_facts``; it never reads
    the environment's true state."""
    return Plan.of(list(executed.actions) + ([failed] if failed is not None else []))


def violations_after(plan: Plan, prefix: Plan, schema: object) -> tuple[str, ...]:
    """The schema's violations of ``plan`` when it starts after ``prefix`` (whose own
    violations are ignored; its effects still apply). Empty: the plan is valid."""
    from lera_flow.action_schemas.validator import validate_plan

    start = len(prefix)
    joined = Plan.of(list(prefix.actions) + list(plan.actions))
    found = validate_plan(joined, schema)  # type: ignore[arg-type]
    out: list[str] = []
    for v in found:
        if v.step < start:
            continue
        step = v.step - start
        old = f"step {v.step + 1}"
        message = v.message
        if message.startswith(old):  # number the step within the candidate plan
            message = f"step {step + 1}" + message[len(old):]
        out.append(message)
    return tuple(out)


def choose(
    rule: VoteRule, plans: Sequence[Plan | None], valid: Sequence[bool | None]
) -> tuple[int | None, bool]:
    """The index of the chosen sample and whether the rule fell back to all parsed plans.

    ``plans[i]`` is sample i's parsed plan (None: it never parsed); ``valid[i]`` its
    validity (None: not checked). ``majority``: the most frequent plan, ties broken by
    the first drawn. ``first_valid``: the first valid plan. ``majority_valid``: the
    majority among valid plans. When no plan is valid, the ``*_valid`` rules fall back
    to the first parsed plan (``first_valid``) or the majority of all parsed plans.
    None: no sample parsed.
    """
    parsed = [i for i, p in enumerate(plans) if p is not None]
    if not parsed:
        return None, False
    if rule == "majority":
        return _majority(plans, parsed), False
    good = [i for i in parsed if valid[i]]
    if not good:
        return (parsed[0] if rule == "first_valid" else _majority(plans, parsed)), True
    return (good[0] if rule == "first_valid" else _majority(plans, good)), False


def _majority(plans: Sequence[Plan | None], among: Sequence[int]) -> int:
    counts = Counter(plans[i].actions for i in among)  # type: ignore[union-attr]
    best = max(counts.values())
    return next(i for i in among if counts[plans[i].actions] == best)  # type: ignore[union-attr]
