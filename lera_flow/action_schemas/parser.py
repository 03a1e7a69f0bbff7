"""Turn model text into a typed ``Plan``: tolerant in what it reads, strict in what it returns.

``parse_plan`` reads the action items of the text (``lera_flow.action_schemas.scan``:
calls, VirtualHome script steps with ``(201)`` or ``(1.201)`` ids, JSON
objects, plans inside JSON fields), finds the plan block
(``lera_flow.action_schemas.blocks``) and checks every entry of it: each must name a
known action or alias with the right number of arguments from the episode's
vocabulary. An entry of the plan's list that is not an action is a
``PlanError`` naming its step, never a shorter plan; an action line outside
the plan block, or a conditional, is a ``PlanError`` naming the line
(``lera_flow.action_schemas.coverage``); prose outside the plan block is ignored. Nothing is ever evaluated; input is capped at
``MAX_TEXT_CHARS`` and scanned in linear time.
"""

from __future__ import annotations

import re

from lera_flow.action_schemas.action_schema import ActionSchema
from lera_flow.action_schemas.blocks import Entry, Stray, choose_block
from lera_flow.action_schemas.coverage import check_conditionals, check_left_out
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.scan import MAX_ARGS, MAX_DEPTH, MAX_ITEMS, Item, clean, scan
from lera_flow.action_schemas.suggest import close_match
from lera_flow.action_schemas.vocabulary import ObjectTable, Vocabulary
from lera_flow.errors import PlanError

__all__ = ["MAX_ARGS", "MAX_DEPTH", "MAX_ITEMS", "MAX_STEPS", "MAX_TEXT_CHARS", "parse_plan", "read_plan"]

MAX_TEXT_CHARS = 256_000
"""Longer model output is rejected outright ("output too long")."""
MAX_STEPS = 500
_MAX_FIELD_DEPTH = 3
"""How deep plans inside JSON string fields are read (a string holding JSON holding a plan...)."""

_ANGLE_ARG_RE = re.compile(r"^<([^<>]*)>\s*(?:\((?:\d{1,9}\s*\.\s*)?(\d{1,9})\))?$")


def parse_plan(
    text: str, schema: ActionSchema, objects: Vocabulary, *, require_end: bool | None = None
) -> Plan:
    """Parse model output into a ``Plan`` over ``objects``, or raise ``PlanError``.

    ``require_end`` (default: whether the schema sets ``ends_with``) demands
    that the plan ends with the schema's final action (e.g. ``done()``).
    A bad vocabulary (not model output) raises ``UsageError``.
    """
    if not isinstance(text, str):
        raise PlanError(f"model output must be text, got {type(text).__name__}")
    if len(text) > MAX_TEXT_CHARS:
        raise PlanError(f"output too long ({len(text)} characters; at most {MAX_TEXT_CHARS})")
    table = ObjectTable(objects)
    entries = _entries(text, schema, depth=0)
    if not entries:
        raise PlanError("empty plan: no actions found in the output")
    if len(entries) > MAX_STEPS:
        raise PlanError(f"plan too long ({len(entries)} steps; at most {MAX_STEPS})")
    actions = [_resolve(step, entry, schema, table) for step, entry in enumerate(entries)]
    end = schema.ends_with
    if end is not None and (require_end if require_end is not None else True):
        for step, action in enumerate(actions[:-1]):
            if action.name == end:
                raise PlanError(f"{end}() must be the last action, found it at step {step + 1}", step=step)
        if actions[-1].name != end:
            raise PlanError(f"the plan must end with {end}()", step=len(actions))
    return Plan(actions=tuple(actions))


def _entries(text: str, schema: ActionSchema, depth: int) -> list[Entry]:
    """The entries of the plan block of ``text``, plans inside JSON fields expanded."""
    clean_text = clean(text)
    bare = [w for w, canon in schema.action_names.items() if not schema.actions[canon].args]
    items = scan(clean_text, schema.action_names, bare)
    expanded: dict[int, list[Entry]] = {}
    for index, item in enumerate(items):
        if item.pieces is not None and item.error is None:
            try:
                expanded[index] = _pieces(item, schema, depth)
            except PlanError as exc:  # kept on the item: it matters only if the item is in the plan
                item.error = exc.reason
    position = {id(item): index for index, item in enumerate(items)}

    def last_action(item: Item) -> Item | None:
        steps = expanded.get(position[id(item)])
        if steps is None:
            return item if item.pieces is None else None
        return steps[-1] if steps and isinstance(steps[-1], Item) else None

    def ends_plan(item: Item) -> bool:
        last = last_action(item)
        return last is not None and schema.ends_with is not None and (
            schema.action_names.get(last.name.lower()) == schema.ends_with
        )

    def is_action(item: Item) -> bool:
        return item.pieces is not None or item.name.lower() in schema.action_names

    if items:
        check_conditionals(clean_text)
    chosen, blocks = choose_block(clean_text, items, ends_plan)
    check_left_out(clean_text, blocks, chosen, is_action)
    out: list[Entry] = []
    for entry in chosen:
        steps = expanded.get(position[id(entry)]) if isinstance(entry, Item) else None
        out.extend(steps if steps is not None else [entry])
    return out


def _pieces(item: Item, schema: ActionSchema, depth: int) -> list[Entry]:
    """The steps of a JSON object's plan field: each string is read as plan text."""
    if depth >= _MAX_FIELD_DEPTH:
        raise PlanError(f"plans nested more than {_MAX_FIELD_DEPTH} levels deep in JSON strings")
    steps: list[Entry] = []
    for piece in item.pieces or ():
        if isinstance(piece, Item):
            steps.append(piece)
            continue
        found = _entries(piece, schema, depth + 1)
        steps.extend(found if found else [Stray(" ".join(piece.split()))])
    if not steps:
        raise PlanError(f"the {item.name!r} field holds no actions")
    return steps


def _resolve(step: int, entry: Entry, schema: ActionSchema, table: ObjectTable) -> Action:
    if isinstance(entry, Stray):
        shown = entry.text if len(entry.text) <= 60 else entry.text[:60] + "…"
        raise PlanError(
            f"{shown!r} is not an action (every entry of the plan's list must be exactly one action)",
            step=step,
        )
    if entry.error is not None:
        raise PlanError(f"{entry.error} ({entry.name[:40]})", step=step)
    raw = entry.name.strip()
    name = schema.action_names.get(raw.lower())
    if name is None:
        raise PlanError(_unknown_action(raw, schema), step=step)
    spec = schema.actions[name]
    if len(entry.args) != len(spec.args):
        raise PlanError(
            f"{name} takes {len(spec.args)} argument(s) {spec.signature(name)}, got {len(entry.args)}",
            step=step,
        )
    args: list[str] = []
    for value in entry.args:
        try:
            args.append(_lookup(value, table))
        except ValueError as exc:
            raise PlanError(f"{exc} in {name}()", step=step) from None
    return Action(name=name, args=tuple(args))


def _lookup(value: str, table: ObjectTable) -> str:
    """Resolve ``value`` as written, else as ``<microwave> (297)`` -> ``microwave (297)``."""
    try:
        return table.resolve(value)
    except ValueError:
        angle = _ANGLE_ARG_RE.match(value.strip())
        if angle is None:
            raise
        inner = angle.group(1).strip()
        return table.resolve(f"{inner} ({angle.group(2)})" if angle.group(2) else inner)


def _unknown_action(raw: str, schema: ActionSchema) -> str:
    shown = raw if len(raw) <= 40 else raw[:40] + "…"
    message = f"unknown action {shown!r}"
    if not raw.isascii():
        message += " (it contains non-ASCII look-alike characters)"
    hint = close_match(raw, list(schema.action_names))
    if hint:
        message += f"; did you mean {schema.action_names[hint.lower()]!r}?"
    else:
        message += "; available: " + ", ".join(schema.actions)
    return message


def read_plan(text: str, schema: ActionSchema, objects: Vocabulary, mode: str = "tolerant") -> Plan:
    """``parse_plan`` (``tolerant``) or the official runner's reading (``strict``,
    ``lera_flow.action_schemas.strict``)."""
    if mode == "strict":
        from lera_flow.action_schemas.strict import parse_strict

        return parse_strict(text, schema, objects)
    return parse_plan(text, schema, objects)
