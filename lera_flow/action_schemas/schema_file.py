"""Read an action schema file: find it, parse it with positions, check it whole.

``load_action_schema`` is how every part of lera-flow gets a schema. Beyond
what the ``ActionSchema`` model checks (types, predicates, effects), it parses
every worked example with the plan parser and runs its new plan through the
validator, so a schema cannot teach a model a plan the schema itself rejects.
Every problem is an ``ActionSchemaError`` at ``file:line:column``. A file is
checked once per content: loads are cached by (resolved path, sha256 of the text).
``parse_action_schema`` runs the same checks on text that never was a file
(the schema a remote environment server sends).
"""

from __future__ import annotations

import hashlib
import os
import threading
from pathlib import Path
from typing import Iterable

from lera_flow import resources
from lera_flow.action_schemas.action_schema import ActionSchema, ActionSchemaFields, schema_problems
from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.validator import validate_plan
from lera_flow.errors import ActionSchemaError, PlanError, SourceLocation, UsageError
from lera_flow.located_validation import parse_model
from lera_flow.lookup import not_found
from lera_flow.yaml_source import DataPath, display_path, parse_yaml_source, read_config_text

_LOADED: dict[tuple[str, str], ActionSchema] = {}
"""(resolved path, sha256 of its text) -> the schema read from it, checked whole."""
_LOADED_LOCK = threading.Lock()


def example_problems(schema: ActionSchema) -> list[tuple[DataPath, str]]:
    """Each worked example (or example answer) whose plans do not parse, or whose new
    plan the validator rejects, as (data path, message); empty when all are fine."""
    problems: list[tuple[DataPath, str]] = []
    for i, ex in enumerate(schema.examples):
        at: DataPath = ("examples", i)
        try:
            parse_plan(ex.old_plan, schema, ex.objects, require_end=False)
        except PlanError as exc:
            problems.append((at + ("old_plan",), str(exc)))
            continue
        except UsageError as exc:  # bad object names in the example's vocabulary
            problems.append((at + ("objects",), str(exc)))
            continue
        try:
            plan = parse_plan(ex.new_plan, schema, ex.objects)
        except PlanError as exc:
            problems.append((at + ("new_plan",), str(exc)))
            continue
        try:
            violations = validate_plan(plan, schema, holding=ex.holding, located=ex.located, facts=ex.facts)
        except UsageError as exc:  # a bad start fact
            problems.append((at + ("facts",), str(exc)))
            continue
        if violations:
            problems.append((at + ("new_plan",), f"the validator rejects this plan: {violations[0].message}"))
    for i, answer in enumerate(schema.answer_examples):
        at = ("answer_examples", i)
        try:
            plan = parse_plan(answer.plan, schema, answer.objects)
        except PlanError as exc:
            problems.append((at + ("plan",), str(exc)))
            continue
        except UsageError as exc:
            problems.append((at + ("objects",), str(exc)))
            continue
        violations = validate_plan(plan, schema, holding=answer.holding, located=())
        if violations:
            problems.append((at + ("plan",), f"the validator rejects this plan: {violations[0].message}"))
    return problems


def load_action_schema(
    name_or_path: str | os.PathLike[str], search_path: Iterable[str | os.PathLike[str]] = ()
) -> ActionSchema:
    """Find (by name or path) and read an action schema; errors carry ``file:line:column``."""
    extra = list(search_path)
    name = os.fspath(name_or_path)
    path = resources.find("action_schemas", name, extra)
    if path is None:
        if Path(name).suffix in (".yaml", ".yml") or os.sep in name:
            raise ActionSchemaError("file not found", location=SourceLocation(display_path(name)))
        raise not_found("action schema", name, resources.available("action_schemas", extra), ActionSchemaError,
                        problem=f"unknown action schema {name!r}")
    text = read_config_text(path, error=ActionSchemaError)
    key = (str(Path(path).resolve()), hashlib.sha256(text.encode("utf-8")).hexdigest())
    with _LOADED_LOCK:
        schema = _LOADED.get(key)
    if schema is None:
        schema = _checked_schema(text, display_path(path))
        with _LOADED_LOCK:
            _LOADED[key] = schema
    return schema.model_copy(update={"source": Path(path)})


def parse_action_schema(text: str, origin: str) -> ActionSchema:
    """An action schema from YAML (or JSON) ``text`` that came from ``origin`` (a label
    shown in messages, e.g. a remote server's field), checked exactly as a schema file
    is; nothing is read from disk. Its ``source`` is None."""
    return _checked_schema(text, origin)


def _checked_schema(text: str, shown: str) -> ActionSchema:
    """The schema in ``text`` (read from ``shown``), checked whole: fields, then worked examples."""
    source = parse_yaml_source(text, shown, error=ActionSchemaError)
    fields = parse_model(source, ActionSchemaFields, error=ActionSchemaError)
    problems = schema_problems(fields)
    if problems:
        where, message = problems[0]
        raise ActionSchemaError(message, location=source.location(where))
    schema = ActionSchema.model_validate(source.data)
    problems = example_problems(schema)
    if problems:
        where, message = problems[0]
        raise ActionSchemaError(message, location=source.location(where))
    return schema
