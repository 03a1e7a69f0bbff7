"""Symbolic plan checking: simulate a plan on the schema's predicates and report violations.

``validate_plan`` walks the plan from a start state (the schema's
``initial_facts``, or ``facts``, plus the ``holding``/``located`` shortcuts),
checks each action's arity, argument types and ``requires`` literals, then
applies its ``deletes`` and ``adds`` -- even after a violation, so one mistake
is reported once. It returns every ``Violation``; the caller decides whether
to reject or warn. The predicate syntax is ``lera_flow.action_schemas.predicates``.

Semantics: the state is a closed-world set of facts (absent = false).
``requires`` literals are checked in order; a positive literal with ``?x``
binds ``x`` to the first matching fact (facts sorted), a ``not`` literal holds
when no fact matches (``*`` = any value). A derived predicate holds when one
of its alternatives has a solution (searched with backtracking). Effects
are computed on the state before the action, ``deletes`` applied before
``adds``; a delete with ``*`` or an unbound variable removes every matching
fact, and an effect with a ``for`` condition applies once per solution.
"""

from __future__ import annotations

import re
from typing import Callable, Iterable, Iterator, Literal as TypingLiteral

from pydantic import BaseModel, ConfigDict

from lera_flow.action_schemas.action_schema import ActionSchema, ActionSpec
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.predicates import Effect, Fact, Literal, parse_fact, show_fact
from lera_flow.action_schemas.render import render_action
from lera_flow.errors import UsageError

Rule = TypingLiteral["empty", "unknown-action", "arity", "domain", "precondition", "ends-with", "end-not-last"]


class Violation(BaseModel):
    """One broken rule at one step (``step`` is 0-based; ``len(plan)`` means "after the end")."""

    model_config = ConfigDict(frozen=True)

    step: int
    action: str | None
    """The step as ``render_action`` writes it (None for a problem after the last step)."""
    rule: Rule
    predicate: str | None = None
    """The schema literal that failed, e.g. ``located(obj)`` (precondition rules only)."""
    message: str


def validate_plan(
    plan: Plan,
    schema: ActionSchema,
    *,
    holding: str | None = None,
    located: Iterable[str] = (),
    facts: Iterable[str | Fact] | None = None,
) -> list[Violation]:
    """Every violation of ``schema``'s rules in ``plan``, in step order (empty: the plan is fine).

    The start state is ``facts`` (strings like ``"closed('fridge (1)')"`` or
    tuples) if given, else the schema's ``initial_facts``; ``holding=x`` adds
    ``holding(x)`` and removes ``hand_empty``; each of ``located`` adds
    ``located(x)``.
    """
    world = _World(schema, _start_state(schema, holding=holding, located=located, facts=facts))
    violations: list[Violation] = []
    if not plan.actions:
        violations.append(Violation(step=0, action=None, rule="empty", message="the plan has no actions"))
    for step, action in enumerate(plan.actions):
        violations += _step(step, action, schema, world)
    end = schema.ends_with
    if end is not None:
        for step, action in enumerate(plan.actions[:-1]):
            if action.name == end:
                violations.append(
                    Violation(
                        step=step,
                        action=render_action(action),
                        rule="end-not-last",
                        message=f"step {step + 1}: {end}() must be the last action",
                    )
                )
        if not plan.actions or plan.actions[-1].name != end:
            violations.append(
                Violation(
                    step=len(plan.actions),
                    action=None,
                    rule="ends-with",
                    message=f"the plan must end with {end}()",
                )
            )
    violations.sort(key=lambda v: v.step)
    return violations


def _start_state(
    schema: ActionSchema,
    *,
    holding: str | None,
    located: Iterable[str],
    facts: Iterable[str | Fact] | None,
) -> set[Fact]:
    if facts is None:
        state = set(schema.initial_state)
    else:
        state = set()
        for fact in facts:
            if isinstance(fact, str):
                try:
                    state.add(parse_fact(fact))
                except ValueError as exc:
                    raise UsageError(f"bad start fact: {exc}") from None
            elif all(isinstance(part, str) for part in fact):
                state.add(tuple(fact))
            else:
                state.add(tuple(str(part) for part in fact))
    if holding is not None:
        state.discard(("hand_empty",))
        state.add(("holding", holding))
    for name in located:
        state.add(("located", name))
    return state


def _step(step: int, action: Action, schema: ActionSchema, world: "_World") -> list[Violation]:
    shown = render_action(action)
    spec = schema.actions.get(action.name)
    if spec is None:
        return [
            Violation(
                step=step,
                action=shown,
                rule="unknown-action",
                message=f"step {step + 1} {shown}: unknown action {action.name!r}",
            )
        ]
    if len(action.args) != len(spec.args):
        return [
            Violation(
                step=step,
                action=shown,
                rule="arity",
                message=f"step {step + 1} {shown}: {action.name} takes {len(spec.args)} argument(s) "
                f"{spec.signature(action.name)}, got {len(action.args)}",
            )
        ]
    found: list[Violation] = []
    for arg_spec, value in zip(spec.args, action.args):
        if not schema.type_matches(arg_spec.type, value):
            found.append(
                Violation(
                    step=step,
                    action=shown,
                    rule="domain",
                    message=f"step {step + 1} {shown}: {arg_spec.name} must be "
                    f"{schema.describe_type(arg_spec.type)}, got {value!r}",
                )
            )
    binding = dict(zip(spec.arg_names, action.args))
    for literal in spec.requires_literals:
        extended = next(world.solutions((literal,), binding), None)
        if extended is None:
            found.append(
                Violation(
                    step=step,
                    action=shown,
                    rule="precondition",
                    predicate=str(literal),
                    message=f"step {step + 1} {shown}: {_explain(literal, binding, schema)}",
                )
            )
        else:
            binding = extended
    _apply(spec, binding, world)
    return found


class _World:
    """The symbolic state, indexed by predicate (and, once a query needs it, by an argument
    position), and the queries over it: conjunctions with backtracking, derived predicates."""

    def __init__(self, schema: ActionSchema, state: set[Fact]) -> None:
        self.schema = schema
        self._by_name: dict[str, set[Fact]] = {}
        self._by_arg: dict[tuple[str, int], dict[str, set[Fact]]] = {}
        self._sorted: dict[tuple, list[Fact]] = {}
        for fact in state:
            self._by_name.setdefault(fact[0], set()).add(fact)

    def add(self, facts: Iterable[Fact]) -> None:
        for fact in facts:
            self._by_name.setdefault(fact[0], set()).add(fact)
            self._changed(fact, lambda bucket: bucket.add(fact))

    def remove(self, facts: Iterable[Fact]) -> None:
        for fact in facts:
            self._by_name.get(fact[0], set()).discard(fact)
            self._changed(fact, lambda bucket: bucket.discard(fact))

    def _changed(self, fact: Fact, update: Callable[[set[Fact]], None]) -> None:
        self._sorted.pop((fact[0],), None)
        for i, value in enumerate(fact[1:]):
            positions = self._by_arg.get((fact[0], i))
            if positions is not None:
                update(positions.setdefault(value, set()))
            self._sorted.pop((fact[0], i, value), None)

    def _positions(self, name: str, i: int) -> dict[str, set[Fact]]:
        positions = self._by_arg.get((name, i))
        if positions is None:
            positions = self._by_arg[(name, i)] = {}
            for fact in self._by_name.get(name, ()):
                if len(fact) > i + 1:
                    positions.setdefault(fact[i + 1], set()).add(fact)
        return positions

    def facts(self, literal: Literal, binding: dict[str, str]) -> list[Fact]:
        """The facts that may match ``literal``, sorted, narrowed by its first ground term."""
        key: tuple = (literal.name,)
        pool: set[Fact] | frozenset[Fact] = self._by_name.get(literal.name, set())
        for i, term in enumerate(literal.terms):
            value = term.value if term.kind == "const" else binding.get(term.value) if term.kind != "any" else None
            if value is not None:
                key, pool = (literal.name, i, value), self._positions(literal.name, i).get(value, frozenset())
                break
        cached = self._sorted.get(key)
        if cached is None:
            cached = self._sorted[key] = sorted(pool)
        return cached

    def solutions(self, literals: tuple[Literal, ...], binding: dict[str, str], depth: int = 0) -> Iterator[dict[str, str]]:
        """Every extension of ``binding`` under which all ``literals`` hold, in fact order."""
        if not literals:
            yield binding
            return
        first, rest = literals[0], literals[1:]
        pred = self.schema.predicates.get(first.name)
        if pred is not None and pred.derived:
            if self._derived_holds(first, binding, depth) != first.negated:
                yield from self.solutions(rest, binding, depth)
            return
        matches = (first.matches(fact, binding) for fact in self.facts(first, binding))
        if first.negated:
            if all(m is None for m in matches):
                yield from self.solutions(rest, binding, depth)
            return
        for extended in matches:
            if extended is not None:
                yield from self.solutions(rest, extended, depth)

    def _derived_holds(self, literal: Literal, binding: dict[str, str], depth: int) -> bool:
        pred = self.schema.predicates[literal.name]
        if depth > len(self.schema.predicates):
            return False  # the schema check forbids cycles; this only bounds the search
        values = literal.ground(binding)
        if values is None:
            return False
        inner = dict(zip(pred.params, values[1:]))
        return any(next(self.solutions(alt, inner, depth + 1), None) is not None for alt in pred.alternatives)


def _apply(spec: ActionSpec, binding: dict[str, str], world: _World) -> None:
    """Deletes, then adds, each computed on the state before the action."""
    removed: set[Fact] = set()
    for effect in spec.deletes_effects:
        for solution in _effect_bindings(effect, binding, world):
            removed.update(f for f in world.facts(effect.literal, solution) if effect.literal.matches(f, solution) is not None)
    added: set[Fact] = set()
    for effect in spec.adds_effects:
        for solution in _effect_bindings(effect, binding, world):
            fact = effect.literal.ground(solution)
            if fact is not None:
                added.add(fact)
    world.remove(removed)
    world.add(added)


def _effect_bindings(effect: Effect, binding: dict[str, str], world: _World) -> Iterator[dict[str, str]]:
    if not effect.condition:
        yield binding
        return
    yield from world.solutions(effect.condition, binding)


def _explain(literal: Literal, binding: dict[str, str], schema: ActionSchema) -> str:
    pred = schema.predicates.get(literal.name)
    template = ""
    if pred is not None:
        template = pred.when_true if literal.negated else pred.when_false
    args = [
        binding.get(t.value, "?" + t.value) if t.kind in ("param", "var") else (t.value if t.kind == "const" else "*")
        for t in literal.terms
    ]
    if template:
        return re.sub(r"\{(\d)\}", lambda m: repr(args[int(m.group(1))]) if int(m.group(1)) < len(args) else m.group(0), template)
    fact = show_fact((literal.name, *args))
    return f"requires {'not ' if literal.negated else ''}{fact}, which does not hold"
