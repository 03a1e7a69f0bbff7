"""Action schemas: the actions an environment understands, as a pydantic model read from YAML.

An ``ActionSchema`` lists each action's typed positional arguments, aliases,
prompt description and STRIPS-like ``requires``/``adds``/``deletes``
(syntax: ``lera_flow.action_schemas.predicates``), plus key facts and few-shot
examples for prompts. The model checks itself (types, predicates, effects,
aliases); ``schema_file.load_action_schema`` finds and reads a schema file with
``file:line:column`` errors and also checks its examples with the parser and
the validator; ``prompting`` renders the texts prompts read. Parsing and
checking plans live in ``parser`` and ``validator``, which import this module
and nothing of theirs is imported here.

A predicate with ``holds_if`` is *derived*: it holds when one of its
alternatives (a conjunction over its ``params``) holds, so ``requires`` can say
"close to it or to something it stands on"; derived predicates are never
added or deleted. An effect may carry a ``for`` condition (see
``lera_flow.action_schemas.predicates``).

Argument types are schema-level rules on object *names*: a type has glob
``patterns`` (``"* block"`` matches any name ending in `` block``, case
insensitive) and/or ``includes`` (other types); a type with neither, and the
implicit type ``object``, match any object of the episode's vocabulary.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import re
from functools import cached_property
from pathlib import Path
from typing import Any, Iterable

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from lera_flow.lookup import closest
from lera_flow.action_schemas.predicates import (
    Effect,
    Fact,
    Literal,
    parse_conjunction,
    parse_effect,
    parse_fact,
    parse_literal,
)
from lera_flow.yaml_source import DataPath

ANY_OBJECT = "object"
"""The implicit argument type that matches every object of the episode."""

_NAME_RE = re.compile(r"[a-z_][a-z0-9_]*")
_OPTIONAL_PREDICATE_FIELDS = ("params", "holds_if")


class TypeSpec(BaseModel):
    """An argument type: which object names belong to it."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    description: str = ""
    patterns: tuple[str, ...] = Field((), description="glob patterns on object names, e.g. '* block'")
    includes: tuple[str, ...] = Field((), description="other types whose objects also belong here")


class PredicateSpec(BaseModel):
    """A predicate of the symbolic state and how to explain it when a check fails."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    args: int = Field(0, ge=0, le=4, description="number of arguments")
    description: str = ""
    when_false: str = Field("", description="message when a required fact is missing; {0}, {1} = its arguments")
    when_true: str = Field("", description="message when a 'not' requirement holds anyway")
    params: tuple[str, ...] = Field((), description="names of the arguments, used in holds_if")
    holds_if: tuple[str, ...] = Field(
        (), description="derived predicate: it holds when one of these conjunctions holds"
    )

    @property
    def derived(self) -> bool:
        return bool(self.holds_if)

    @cached_property
    def alternatives(self) -> tuple[tuple[Literal, ...], ...]:
        return tuple(parse_conjunction(text, self.params) for text in self.holds_if)


class ArgSpec(BaseModel):
    """One positional argument of an action."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str = Field(pattern=r"^[a-z_][a-z0-9_]*$")
    type: str = ANY_OBJECT


class ActionSpec(BaseModel):
    """One action: signature, prompt description, aliases, preconditions and effects."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    description: str
    plus_description: str = Field(
        "", description="lera-flow's own fuller description, shown by the *-plus pipelines (default: description)"
    )
    args: tuple[ArgSpec, ...] = Field((), description="positional arguments, as {name: type} in order")
    aliases: tuple[str, ...] = ()
    requires: tuple[str, ...] = Field((), description="literals that must hold before the action")
    adds: tuple[str, ...] = Field((), description="atoms that hold after the action")
    deletes: tuple[str, ...] = Field((), description="atoms that stop holding ('*' matches any value)")

    @field_validator("args", mode="before")
    @classmethod
    def _args_from_mapping(cls, value: Any) -> Any:
        if isinstance(value, dict):
            return [{"name": k, "type": v} for k, v in value.items()]
        return value

    @property
    def arg_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.args)

    @cached_property
    def requires_literals(self) -> tuple[Literal, ...]:
        return tuple(parse_literal(t, self.arg_names) for t in self.requires)

    @cached_property
    def adds_effects(self) -> tuple[Effect, ...]:
        return tuple(parse_effect(t, self.arg_names) for t in self.adds)

    @cached_property
    def deletes_effects(self) -> tuple[Effect, ...]:
        return tuple(parse_effect(t, self.arg_names) for t in self.deletes)

    def signature(self, name: str) -> str:
        inner = ", ".join(f"{a.name}: {a.type}" for a in self.args)
        return f"{name}({inner})"


class Example(BaseModel):
    """A few-shot replanning example for the Replan prompt (checked when the schema loads)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    instruction: str
    objects: tuple[str, ...] = Field(description="the example scene's object vocabulary")
    old_plan: str
    failure: str
    explanation: str = ""
    new_plan: str
    holding: str | None = Field(None, description="object in the gripper when replanning starts")
    located: tuple[str, ...] = Field((), description="objects already located when replanning starts")
    facts: tuple[str, ...] | None = Field(
        None, description="the symbolic state when replanning starts (default: the schema's initial_facts)"
    )


class AnswerExample(BaseModel):
    """An example answer of the official-content Replan prompts: a plan that shows the format only."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    objects: tuple[str, ...] = Field(description="the example's object vocabulary")
    plan: str
    holding: str | None = Field(None, description="object in the gripper when the plan starts")


class ActionSchemaFields(BaseModel):
    """The fields of an action schema, without the cross-field checks (see ``ActionSchema``)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    description: str = ""
    version: int = 1
    types: dict[str, TypeSpec] = {}
    predicates: dict[str, PredicateSpec] = {}
    initial_facts: tuple[str, ...] = Field((), description="facts true when a plan starts")
    actions: dict[str, ActionSpec]
    ends_with: str | None = Field(None, description="action every plan must end with (e.g. done)")
    key_facts: tuple[str, ...] = Field((), description="short environment facts for the Look prompt")
    failure_hints: tuple[str, ...] = Field(
        (), description="what can go wrong during execution, told to every stage (the official prompts' hint)"
    )
    explain_hints: tuple[str, ...] = Field(
        (), description="what the Explain stage's hint adds to failure_hints (input.explain_failure_hints)"
    )
    rules: tuple[str, ...] = Field((), description="rules of thumb for plans (the official prompts' advice)")
    list_calls: bool = Field(
        False, description="prompts spell out every action with every object it takes (official tabletop prompts)"
    )
    examples: tuple[Example, ...] = ()
    answer_examples: tuple[AnswerExample, ...] = Field(
        (), description="example answers of the official-content Replan prompts (default: the examples' new plans)"
    )
    source: Path | None = Field(None, exclude=True, description="where the schema was loaded from")


class ActionSchema(ActionSchemaFields):
    """A checked action schema; see the module docstring for the type and predicate rules."""

    @model_validator(mode="after")
    def _check(self) -> "ActionSchema":
        problems = schema_problems(self)
        if problems:
            where, message = problems[0]
            raise ValueError(f"{'.'.join(map(str, where))}: {message}")
        return self

    # -- lookups -------------------------------------------------------------

    @cached_property
    def action_names(self) -> dict[str, str]:
        """Lowercase action names and aliases -> canonical action name."""
        table = {name.lower(): name for name in self.actions}
        for name, spec in self.actions.items():
            for alias in spec.aliases:
                table[alias.lower()] = name
        return table

    @cached_property
    def initial_state(self) -> frozenset[Fact]:
        return frozenset(parse_fact(f) for f in self.initial_facts)

    def type_matches(self, type_name: str, obj: str) -> bool:
        """Whether object name ``obj`` belongs to argument type ``type_name``."""
        return _matches(self.types, type_name, obj.casefold(), depth=0)

    def describe_type(self, type_name: str) -> str:
        """``a block (a name matching '* block')`` style text for messages."""
        patterns = sorted(_patterns(self.types, type_name, depth=0))
        spec = self.types.get(type_name)
        head = spec.description if spec and spec.description else f"a {type_name}"
        if not patterns:
            return head
        return f"{head} (a name matching {' or '.join(repr(p) for p in patterns)})"

    def content_hash(self) -> str:
        """sha256 of the canonical JSON of the schema (action order included).

        Optional fields that a schema leaves empty (derived predicates, example
        facts) are left out, so a schema that does not use them keeps the hash
        it had before they existed, and recorded cassettes stay valid."""
        data = self.model_dump(mode="json")
        for pred in data.get("predicates", {}).values():
            for key in _OPTIONAL_PREDICATE_FIELDS:
                if not pred.get(key):
                    pred.pop(key, None)
        for example in data.get("examples", []):
            if example.get("facts") is None:
                example.pop("facts", None)
        for action in data.get("actions", {}).values():
            if not action.get("plus_description"):
                action.pop("plus_description", None)
        for key in ("explain_hints", "answer_examples"):
            if not data.get(key):
                data.pop(key, None)
        payload = {"schema": data, "action_order": list(self.actions)}
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _matches(types: dict[str, TypeSpec], type_name: str, folded: str, depth: int) -> bool:
    if depth > len(types) + 1:
        return False
    spec = types.get(type_name)
    if spec is None:
        return type_name == ANY_OBJECT
    if not spec.patterns and not spec.includes:
        return True
    if any(fnmatch.fnmatchcase(folded, p.casefold()) for p in spec.patterns):
        return True
    return any(_matches(types, t, folded, depth + 1) for t in spec.includes)


def _patterns(types: dict[str, TypeSpec], type_name: str, depth: int) -> set[str]:
    spec = types.get(type_name)
    if spec is None or depth > len(types) + 1:
        return set()
    found = set(spec.patterns)
    for t in spec.includes:
        found |= _patterns(types, t, depth + 1)
    return found


def schema_problems(schema: ActionSchemaFields) -> list[tuple[DataPath, str]]:
    """Cross-field problems as (data path, message), in file order; empty when fine."""
    problems: list[tuple[DataPath, str]] = []
    known_types = set(schema.types) | {ANY_OBJECT}
    for tname, tspec in schema.types.items():
        for i, inc in enumerate(tspec.includes):
            if inc not in known_types:
                hint = _hint(inc, known_types)
                problems.append((("types", tname, "includes", i), f"unknown type {inc!r}{hint}"))
        if _includes_cycle(schema.types, tname):
            problems.append((("types", tname), f"type {tname!r} includes itself"))
    for pname, pspec in schema.predicates.items():
        if not _NAME_RE.fullmatch(pname):
            problems.append((("predicates", pname), f"predicate name {pname!r} must be lowercase letters, digits, _"))
        problems += _derived_problems(schema, pname, pspec)
    seen_names: dict[str, str] = {}
    for aname, spec in schema.actions.items():
        at: DataPath = ("actions", aname)
        if not _NAME_RE.fullmatch(aname):
            problems.append((at, f"action name {aname!r} must be lowercase letters, digits, _"))
        seen_names[aname] = aname
        if len(set(spec.arg_names)) != len(spec.args):
            problems.append((at + ("args",), "argument names must be distinct"))
        for arg in spec.args:
            if arg.type not in known_types:
                problems.append((at + ("args",), f"unknown type {arg.type!r} for argument {arg.name!r}{_hint(arg.type, known_types)}"))
        problems += _literal_problems(schema, spec, at)
    for aname, spec in schema.actions.items():
        for i, alias in enumerate(spec.aliases):
            where = ("actions", aname, "aliases", i)
            if not _NAME_RE.fullmatch(alias):
                problems.append((where, f"alias {alias!r} must be lowercase letters, digits, _"))
            elif alias in seen_names:
                problems.append((where, f"alias {alias!r} is already the name or an alias of {seen_names[alias]!r}"))
            seen_names[alias] = aname
    if schema.ends_with is not None and schema.ends_with not in schema.actions:
        problems.append((("ends_with",), f"unknown action {schema.ends_with!r}{_hint(schema.ends_with, schema.actions)}"))
    for i, text in enumerate(schema.initial_facts):
        problems += _fact_problems(schema, text, ("initial_facts", i))
    return problems


def _hint(word: str, choices: Iterable[str]) -> str:
    suggestion = closest(word, choices)
    return f"; did you mean {suggestion!r}?" if suggestion else ""


def _includes_cycle(types: dict[str, TypeSpec], start: str) -> bool:
    stack = list(types[start].includes)
    seen: set[str] = set()
    while stack:
        current = stack.pop()
        if current == start:
            return True
        if current in seen or current not in types:
            continue
        seen.add(current)
        stack.extend(types[current].includes)
    return False


def _literal_problems(schema: ActionSchemaFields, spec: ActionSpec, at: DataPath) -> list[tuple[DataPath, str]]:
    problems: list[tuple[DataPath, str]] = []
    bound: set[str] = set()
    for i, text in enumerate(spec.requires):
        where = at + ("requires", i)
        try:
            lit = parse_literal(text, spec.arg_names)
        except ValueError as exc:
            problems.append((where, str(exc)))
            continue
        problems += [(where, m) for m in _use_problems(schema, lit, bound)]
        if not lit.negated:
            bound |= lit.variables()
    for section in ("deletes", "adds"):
        for i, text in enumerate(getattr(spec, section)):
            where = at + (section, i)
            try:
                effect = parse_effect(text, spec.arg_names)
            except ValueError as exc:
                problems.append((where, str(exc)))
                continue
            known = set(bound)
            for lit in effect.condition:
                problems += [(where, m) for m in _use_problems(schema, lit, known)]
                if not lit.negated:
                    known |= lit.variables()
            lit = effect.literal
            problems += [(where, m) for m in _use_problems(schema, lit, known, checked_vars=False)]
            if lit.negated:
                problems.append((where, f"{section} lists atoms; 'not' is only for requires"))
            unbound = lit.variables() - known
            if unbound:
                problems.append((where, f"variable ?{sorted(unbound)[0]} is not bound by a requires literal"))
            if section == "adds" and any(t.kind == "any" for t in lit.terms):
                problems.append((where, "'*' is not allowed in adds"))
            pred = schema.predicates.get(lit.name)
            if pred is not None and pred.derived:
                problems.append((where, f"{lit.name!r} is derived (holds_if); it cannot be added or deleted"))
    return problems


def _use_problems(
    schema: ActionSchemaFields, lit: Literal, bound: set[str], *, checked_vars: bool = True
) -> list[str]:
    """Problems with one use of a predicate: undeclared, wrong arity, a derived one with a loose term."""
    pred = schema.predicates.get(lit.name)
    if pred is None:
        return [f"undeclared predicate {lit.name!r}{_hint(lit.name, schema.predicates)} (declare it under predicates:)"]
    if pred.args != len(lit.terms):
        return [f"predicate {lit.name!r} takes {pred.args} argument(s), got {len(lit.terms)}"]
    if pred.derived and checked_vars:
        loose = [t for t in lit.terms if t.kind == "any" or (t.kind == "var" and t.value not in bound)]
        if loose:
            return [f"derived predicate {lit.name!r} needs bound arguments (no '*' or new ?variables)"]
    return []


def _derived_problems(schema: ActionSchemaFields, name: str, spec: PredicateSpec) -> list[tuple[DataPath, str]]:
    at: DataPath = ("predicates", name)
    if not spec.holds_if:
        return [(at + ("params",), "params are only used with holds_if")] if spec.params else []
    if len(spec.params) != spec.args or len(set(spec.params)) != spec.args:
        return [(at + ("params",), f"a derived predicate names its {spec.args} argument(s) in params, distinctly")]
    problems: list[tuple[DataPath, str]] = []
    for i, text in enumerate(spec.holds_if):
        try:
            literals = parse_conjunction(text, spec.params)
        except ValueError as exc:
            problems.append((at + ("holds_if", i), str(exc)))
            continue
        bound: set[str] = set()
        for lit in literals:
            problems += [(at + ("holds_if", i), m) for m in _use_problems(schema, lit, bound)]
            if lit.name == name or _derives_from(schema, lit.name, name, depth=0):
                problems.append((at + ("holds_if", i), f"derived predicate {name!r} depends on itself"))
            if not lit.negated:
                bound |= lit.variables()
    return problems


def _derives_from(schema: ActionSchemaFields, current: str, target: str, depth: int) -> bool:
    spec = schema.predicates.get(current)
    if spec is None or not spec.holds_if or depth > len(schema.predicates):
        return False
    for text in spec.holds_if:
        try:
            literals = parse_conjunction(text, spec.params)
        except ValueError:
            continue
        for lit in literals:
            if lit.name == target or _derives_from(schema, lit.name, target, depth + 1):
                return True
    return False


def _fact_problems(schema: ActionSchemaFields, text: str, where: DataPath) -> list[tuple[DataPath, str]]:
    try:
        fact = parse_fact(text)
    except ValueError as exc:
        return [(where, str(exc))]
    pred = schema.predicates.get(fact[0])
    if pred is None:
        return [(where, f"undeclared predicate {fact[0]!r}{_hint(fact[0], schema.predicates)}")]
    if pred.args != len(fact) - 1:
        return [(where, f"predicate {fact[0]!r} takes {pred.args} argument(s), got {len(fact) - 1}")]
    if pred.derived:
        return [(where, f"{fact[0]!r} is derived (holds_if); it is never a fact of its own")]
    return []
