"""The tiny STRIPS-like predicate language of action schemas.

A literal is ``name`` or ``name(term, ...)``, optionally prefixed by ``not ``.
A term is an action parameter (``obj``), a variable bound by matching the
state (``?x``), a wildcard (``*``, any value) or a quoted constant
(``'table'``). A conjunction is literals separated by commas
(``close(?y), near(?y, x)``); an effect may carry a condition,
``close(?x) for inside(?x, obj)``: it applies once for every way the
condition holds before the action. Ground facts (the symbolic state) are
tuples ``(name, arg, ...)``; ``parse_fact`` reads ``holding('cyan block')``.
Checking a plan against these literals is ``lera_flow.action_schemas.validator``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable, Mapping

Fact = tuple[str, ...]
"""A ground atom: predicate name then its arguments, e.g. ``("located", "red bowl")``."""

_NAME = r"[a-z_][a-z0-9_]*"
_QUOTED = r"'(?:[^'\\]|\\.)*'|\"(?:[^\"\\]|\\.)*\""
_TERM = rf"\?{_NAME}|\*|{_NAME}|{_QUOTED}"
_LITERAL_RE = re.compile(
    rf"\s*(?P<neg>not\s+)?(?P<name>{_NAME})\s*(?:\((?P<terms>\s*(?:(?:{_TERM})\s*(?:,\s*(?:{_TERM})\s*)*)?)\))?\s*"
)
_TERM_RE = re.compile(rf"\s*({_TERM})\s*(?:,|$)")
_FOR_RE = re.compile(r"\s+for\s+")


@dataclass(frozen=True)
class Term:
    """One argument position of a literal."""

    kind: str
    """``param`` (an action argument), ``var`` (``?x``), ``any`` (``*``) or ``const``."""
    value: str = ""


@dataclass(frozen=True)
class Literal:
    """A possibly negated atom with unground terms, e.g. ``not holding(target)``."""

    name: str
    terms: tuple[Term, ...] = ()
    negated: bool = False

    def __str__(self) -> str:
        inner = ", ".join(_show_term(t) for t in self.terms)
        atom = f"{self.name}({inner})" if self.terms else self.name
        return f"not {atom}" if self.negated else atom

    def ground(self, binding: Mapping[str, str]) -> Fact | None:
        """The fact this literal names under ``binding``; None if a term is unbound or ``*``."""
        args: list[str] = []
        for term in self.terms:
            if term.kind == "const":
                args.append(term.value)
            elif term.kind in ("param", "var") and term.value in binding:
                args.append(binding[term.value])
            else:
                return None
        return (self.name, *args)

    def matches(self, fact: Fact, binding: Mapping[str, str]) -> dict[str, str] | None:
        """Extend ``binding`` so this (positive) atom equals ``fact``; None if it cannot."""
        if fact[0] != self.name or len(fact) - 1 != len(self.terms):
            return None
        extended = dict(binding)
        for term, value in zip(self.terms, fact[1:]):
            if term.kind == "any":
                continue
            if term.kind == "const":
                if value != term.value:
                    return None
                continue
            bound = extended.get(term.value)
            if bound is None:
                if term.kind == "param":
                    return None
                extended[term.value] = value
            elif bound != value:
                return None
        return extended

    def variables(self) -> set[str]:
        return {t.value for t in self.terms if t.kind == "var"}


def _show_term(term: Term) -> str:
    if term.kind == "var":
        return "?" + term.value
    if term.kind == "any":
        return "*"
    if term.kind == "const":
        return quote(term.value)
    return term.value


def quote(value: str) -> str:
    """``value`` as a single-quoted constant (backslash-escaped)."""
    return "'" + value.replace("\\", "\\\\").replace("'", "\\'") + "'"


def _unquote(text: str) -> str:
    return re.sub(r"\\(.)", r"\1", text[1:-1])


def parse_literal(text: str, params: Iterable[str] = ()) -> Literal:
    """Parse ``[not ]name[(term, ...)]``; bare names must be one of ``params``.

    Raises ``ValueError`` with a readable reason (the schema loader adds the
    file position).
    """
    match = _LITERAL_RE.fullmatch(text)
    if match is None and text.count("(") != text.count(")"):
        raise ValueError(
            f"cannot read predicate {text!r}: unbalanced parentheses (in a YAML [...] list, "
            "quote a predicate that contains a comma, e.g. \"on(?held, target)\")"
        )
    if match is None:
        raise ValueError(
            f"cannot read predicate {text!r}; write name, name(arg, ...) or not name(arg, ...) "
            "with lowercase names, action parameters, ?variables, * or 'constants'"
        )
    if match.group("name") == "not":
        raise ValueError(f"'not' needs a predicate after it: {text!r}")
    allowed = set(params)
    terms: list[Term] = []
    raw_terms = match.group("terms")
    if raw_terms is not None and raw_terms.strip():
        pos = 0
        while pos < len(raw_terms):
            found = _TERM_RE.match(raw_terms, pos)
            if found is None:  # pragma: no cover - the literal regex already matched
                raise ValueError(f"cannot read the arguments of {text!r}")
            raw = found.group(1)
            pos = found.end()
            if raw.startswith("?"):
                terms.append(Term("var", raw[1:]))
            elif raw == "*":
                terms.append(Term("any"))
            elif raw[0] in "'\"":
                terms.append(Term("const", _unquote(raw)))
            elif raw in allowed:
                terms.append(Term("param", raw))
            else:
                choices = ", ".join(sorted(allowed)) or "none"
                raise ValueError(
                    f"{raw!r} in {text.strip()!r} is not a parameter of this action "
                    f"(parameters: {choices}); use ?{raw} for a variable or '{raw}' for a constant"
                )
    return Literal(name=match.group("name"), terms=tuple(terms), negated=bool(match.group("neg")))


def parse_fact(text: str) -> Fact:
    """Parse a ground fact such as ``hand_empty`` or ``holding('cyan block')``."""
    literal = parse_literal(text)
    if literal.negated:
        raise ValueError(f"a fact cannot be negated: {text!r}")
    fact = literal.ground({})
    if fact is None:
        raise ValueError(f"a fact needs quoted constant arguments: {text!r}")
    return fact


def show_fact(fact: Fact) -> str:
    """``("located", "red bowl")`` -> ``located('red bowl')``."""
    if len(fact) == 1:
        return fact[0]
    return f"{fact[0]}({', '.join(quote(a) for a in fact[1:])})"


@dataclass(frozen=True)
class Effect:
    """An atom an action adds or deletes, applied for every solution of ``condition``."""

    literal: Literal
    condition: tuple[Literal, ...] = ()

    def __str__(self) -> str:
        if not self.condition:
            return str(self.literal)
        return f"{self.literal} for {', '.join(str(c) for c in self.condition)}"


def split_conjunction(text: str) -> list[str]:
    """``"close(?y), near(?y, x)"`` -> ``["close(?y)", "near(?y, x)"]`` (commas outside brackets
    and quotes separate the literals)."""
    parts: list[str] = []
    depth = 0
    quote = ""
    start = 0
    escaped = False
    for i, ch in enumerate(text):
        if quote:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [part.strip() for part in parts]


def parse_conjunction(text: str, params: Iterable[str] = ()) -> tuple[Literal, ...]:
    """Literals separated by commas; an empty part is an error."""
    parts = split_conjunction(text)
    if any(not p for p in parts):
        raise ValueError(f"empty literal in {text.strip()!r}")
    names = tuple(params)
    return tuple(parse_literal(p, names) for p in parts)


def parse_effect(text: str, params: Iterable[str] = ()) -> Effect:
    """``atom`` or ``atom for condition``, e.g. ``close(?x) for inside(?x, obj)``."""
    names = tuple(params)
    head, sep, condition = _split_for(text)
    literal = parse_literal(head, names)
    return Effect(literal=literal, condition=parse_conjunction(condition, names) if sep else ())


def _split_for(text: str) -> tuple[str, str, str]:
    found = _FOR_RE.search(text)
    if found is None:
        return text, "", ""
    return text[: found.start()], "for", text[found.end() :]
