"""Every call an episode's objects allow: the official prompts' list of available actions.

Each action with every object (or combination) its argument types accept, in the
Replan format; only schemas with ``list_calls`` want it (a household list would be huge).
"""

from __future__ import annotations

import itertools
from typing import Mapping, Sequence

from lera_flow.action_schemas.action_schema import ActionSchema
from lera_flow.action_schemas.plan import Action
from lera_flow.action_schemas.render import render_action

Vocabulary = Sequence[str] | Mapping[str, object]


def canonical_objects(objects: Vocabulary) -> list[str]:
    """The canonical object names of a vocabulary (a mapping's values, flattened), in order."""
    if not isinstance(objects, Mapping):
        return list(dict.fromkeys(objects))
    names: list[str] = []
    for value in objects.values():
        names += [value] if isinstance(value, str) else list(value)  # type: ignore[arg-type]
    return list(dict.fromkeys(names))


def episode_calls(schema: ActionSchema, objects: Vocabulary) -> list[Action]:
    """Each action with each fitting combination of objects."""
    names = canonical_objects(objects)
    calls: list[Action] = []
    for name, spec in schema.actions.items():
        choices = [[o for o in names if schema.type_matches(arg.type, o)] for arg in spec.args]
        calls += [Action.of(name, *args) for args in itertools.product(*choices)]
    return calls


def render_calls(schema: ActionSchema, objects: Vocabulary) -> str:
    """The calls as one comma-separated line, or empty when the schema does not list them."""
    if not schema.list_calls:
        return ""
    return ", ".join(render_action(a) for a in episode_calls(schema, objects))
