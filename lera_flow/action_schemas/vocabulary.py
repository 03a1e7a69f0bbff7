"""The episode's object vocabulary: which names a plan may mention, and how surface names resolve.

A vocabulary is a sequence of canonical names, or a mapping surface name ->
canonical name (or a sequence of candidates, which makes that surface name
ambiguous). Lookup forgives case, repeated spaces, a leading article and
``microwave(297)`` spacing; anything else is unknown, with a did-you-mean.
Allowed names: 1-120 characters, single spaces only, no control or format
characters, no quote as first or last character, no code fence, at most 8
opening brackets (so that every name renders and parses back exactly).
"""

from __future__ import annotations

import re
import unicodedata
from functools import lru_cache
from typing import Mapping, Sequence, Union

from lera_flow.errors import UsageError
from lera_flow.lookup import closest

Vocabulary = Union[Sequence[str], Mapping[str, Union[str, Sequence[str]]]]
"""What ``parse_plan`` accepts as ``objects``."""

MAX_NAME_CHARS = 120

_ARTICLE_RE = re.compile(r"^(?:the|a|an)\s+", re.IGNORECASE)
_ID_SPACING_RE = re.compile(r"\s*\(\s*(\d+)\s*\)$")
_ID_RE = re.compile(r"\((\d+)\)$")
_QUOTES = "'\"`\u2018\u2019\u201c\u201d"


def object_name_problem(name: object) -> str | None:
    """Why ``name`` cannot be an object name, or None when it can."""
    if not isinstance(name, str):
        return f"object names are strings, got {type(name).__name__}"
    return _string_name_problem(name)


@lru_cache(maxsize=1 << 16)
def _string_name_problem(name: str) -> str | None:
    """``object_name_problem`` for a string (cached: scene graphs repeat their names)."""
    if not name:
        return "object names cannot be empty"
    if len(name) > MAX_NAME_CHARS:
        return f"object names have at most {MAX_NAME_CHARS} characters"
    if name[0] in _QUOTES or name[-1] in _QUOTES:
        return f"object name {name!r} starts or ends with a quote character"
    if "```" in name or "~~~" in name or sum(name.count(b) for b in "([{") > 8:
        return f"object name {name!r} contains a code fence or more than 8 opening brackets"
    if " ".join(name.split()) != name:
        return f"object name {name!r} has leading, trailing, repeated or non-space whitespace"
    for ch in name:
        if unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"):
            return f"object name {name!r} contains the control or format character U+{ord(ch):04X}"
    return None


class ObjectTable:
    """Resolves surface names from model output to the vocabulary's canonical names."""

    def __init__(self, objects: Vocabulary) -> None:
        exact: dict[str, list[str]] = {}
        if isinstance(objects, Mapping):
            for surface, target in objects.items():
                candidates = [target] if isinstance(target, str) else list(target)
                for name in [surface, *candidates]:
                    problem = object_name_problem(name)
                    if problem:
                        raise UsageError(f"bad object vocabulary: {problem}")
                exact[surface] = _unique(candidates)
            for canonical in {c for cands in list(exact.values()) for c in cands}:
                exact.setdefault(canonical, [canonical])
        elif isinstance(objects, (str, bytes)):
            raise UsageError("the object vocabulary must be a sequence or mapping of names, not one string")
        else:
            for name in objects:
                problem = object_name_problem(name)
                if problem:
                    raise UsageError(f"bad object vocabulary: {problem}")
                exact[name] = [name]
        self._exact = exact
        folded: dict[str, list[str]] = {}
        for surface, cands in exact.items():
            folded[surface.casefold()] = _unique(folded.get(surface.casefold(), []) + cands)
        self._folded = folded
        self.canonical: tuple[str, ...] = tuple(sorted({c for cands in exact.values() for c in cands}))

    def resolve(self, raw: str) -> str:
        """The canonical name for ``raw``; ``ValueError`` says why there is none."""
        text = " ".join(raw.split())
        if len(text) > MAX_NAME_CHARS:
            raise ValueError(f"unknown object {text[:40]!r}… ({len(text)} characters; names are short)")
        for candidate in _variants(text):
            cands = self._exact.get(candidate) or self._folded.get(candidate.casefold())
            if cands:
                if len(cands) > 1:
                    listed = " or ".join(repr(c) for c in cands)
                    raise ValueError(f"ambiguous object {text!r}: could be {listed}")
                return cands[0]
        if not self.canonical:
            raise ValueError(f"unknown object {text!r} (the scene has no objects)")
        hint = closest(text, self.canonical)
        suffix = f"; did you mean {hint!r}?" if hint else ""
        by_id = self._by_id(text)
        if by_id.startswith("the id"):
            raise ValueError(f"unknown object {text!r}: {by_id}")
        if by_id:
            raise ValueError(f"unknown object {text!r}: {by_id}{suffix}")
        raise ValueError(f"unknown object {text!r}{suffix}")

    def _by_id(self, text: str) -> str:
        """What is wrong when ``text`` ends with an id ``(N)``: no such id, or another object's."""
        found = _ID_RE.search(" ".join(_ID_SPACING_RE.sub(r" (\1)", text).split()))
        ids = {m.group(1): c for c in self.canonical if (m := _ID_RE.search(c)) is not None}
        if found is None or not ids:
            return ""
        owner = ids.get(found.group(1))
        if owner is None:
            return f"no object has the id {found.group(1)}"
        return f"the id {found.group(1)} is {owner!r}"


def _variants(text: str) -> list[str]:
    out = [text]
    bare = _ARTICLE_RE.sub("", text)
    if bare != text and bare:
        out.append(bare)
    for item in list(out):
        spaced = _ID_SPACING_RE.sub(r" (\1)", item)
        if spaced != item:
            out.append(spaced)
    return out


def _unique(items: list[str]) -> list[str]:
    return list(dict.fromkeys(items))
