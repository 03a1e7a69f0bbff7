"""The strict reading of a plan: exactly as the official LERa runner reads one (Table I).

The official runner (AmpiroMax/LERa, ``PyBulletExps/utils.py``: ``Replanner.replan``
and ``validate_plan``) trims the answer, strips ``[`` and ``]`` from both ends, splits
it on ``", "``, renames ``place_on_top_of`` to ``place`` in each item, strips single
and then double quotes from each item's ends, and accepts the plan only when every
item is verbatim one of the available actions (each action with each object of the
scene, ``done()``). Anything else ends the episode; it never re-asks and it does not
demand a final ``done()``. ``parse_strict`` does the same and names the first item
that is not an available action. The tolerant reading is ``lera_flow.action_schemas.parser``.
"""

from __future__ import annotations

from lera_flow.action_schemas.action_schema import ActionSchema
from lera_flow.action_schemas.calls import canonical_objects
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.render import render_action
from lera_flow.action_schemas.vocabulary import Vocabulary
from lera_flow.errors import PlanError

OFFICIAL_RENAMES = (("place_on_top_of", "place"),)
"""Text the official runner replaces in each item before it compares it."""


def strict_items(text: str) -> list[str]:
    """The items of an answer as the official runner cuts it, renamed and unquoted."""
    items = text.strip().strip("\n").strip("[]").split(", ")
    out = []
    for item in items:
        for old, new in OFFICIAL_RENAMES:
            item = item.replace(old, new)
        out.append(item.strip("'").strip('"'))
    return out


def parse_strict(text: str, schema: ActionSchema, objects: Vocabulary) -> Plan:
    """The plan, when every item of ``text`` is verbatim an available action; else ``PlanError``."""
    if not isinstance(text, str):
        raise PlanError(f"model output must be text, got {type(text).__name__}")
    names = set(canonical_objects(objects))
    actions = []
    for step, item in enumerate(strict_items(text)):
        action = _available(item, schema, names)
        if action is None:
            shown = item if len(item) <= 60 else item[:60] + "…"
            raise PlanError(
                f"{shown!r} is not one of the available actions (the strict reading takes each item "
                "of the list verbatim, as the official LERa runner does)",
                step=step,
            )
        actions.append(action)
    return Plan(actions=tuple(actions))


def _available(item: str, schema: ActionSchema, objects: set[str]) -> Action | None:
    """The action ``item`` is, when it is exactly how an available action is written."""
    name, paren, rest = item.partition("(")
    spec = schema.actions.get(name)
    if spec is None or not paren or not rest.endswith(")"):
        return None
    inner = rest[:-1]
    if not spec.args:
        args: list[str] = [] if inner == "" else ["\x00"]
    elif len(inner) >= 2 and inner[0] == "'" and inner[-1] == "'":
        args = inner[1:-1].split("', '")
    else:
        return None
    if len(args) != len(spec.args) or not all(a in objects for a in args):
        return None
    action = Action(name=name, args=tuple(args))
    return action if render_action(action) == item else None
