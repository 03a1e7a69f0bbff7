"""Find a thing by name, or raise an error that lists the choices and the closest one.

``find_named(kind, name, choices, error)`` is every lookup by name (pipelines,
stage specs, action schemas, environments, options, stages, request fields);
``not_found`` builds its error for a caller that looks the name up itself, and
``closest`` is the did-you-mean alone. Not for parsing plans: action names have
their own, stricter matcher (``lera_flow.action_schemas.suggest``).
"""

from __future__ import annotations

import difflib
from typing import Iterable, Mapping, TypeVar

from lera_flow.errors import ConfigError, LeraFlowError, SourceLocation, UsageError

V = TypeVar("V")
E = TypeVar("E", bound=LeraFlowError)


def closest(word: str, choices: Iterable[str]) -> str | None:
    """The closest of ``choices`` to ``word``, or None if nothing is close."""
    matches = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return matches[0] if matches else None


def not_found(
    kind: str,
    name: str,
    choices: Iterable[str],
    error: type[E] = UsageError,  # type: ignore[assignment]
    *,
    problem: str | None = None,
    near: str | None = None,
    location: SourceLocation | None = None,
) -> E:
    """The error for ``name``, which is no ``kind`` among ``choices``.

    ``problem`` replaces the default wording (``unknown KIND 'NAME'``; a config file's
    error: ``no KIND named 'NAME'``); ``near`` is the word to suggest for, when it is
    not ``name`` itself (a file's stem). A ``ConfigError`` class gets the choices as
    ``expected`` and the suggestion as ``suggestion`` (it formats them, at ``location``);
    any other reads ``PROBLEM (KINDs: a, b); did you mean 'x'?``.
    """
    names = [str(c) for c in choices]
    suggestion = closest(near if near is not None else name, names)
    if issubclass(error, ConfigError):
        return error(  # type: ignore[return-value]
            problem or f"no {kind} named {name!r}", location=location,
            expected="one of " + (", ".join(names) or "(none found)"), suggestion=suggestion,
        )
    text = (problem or f"unknown {kind} {name!r}") + f" ({kind}s: {', '.join(names) or 'none'})"
    return error(text + (f"; did you mean {suggestion!r}?" if suggestion else ""))


def find_named(
    kind: str,
    name: str,
    choices: Mapping[str, V],
    error: type[E] = UsageError,  # type: ignore[assignment]
    *,
    problem: str | None = None,
    location: SourceLocation | None = None,
) -> V:
    """``choices[name]``, or ``not_found``'s error (the choices listed, the closest suggested)."""
    try:
        return choices[name]
    except KeyError:
        raise not_found(kind, name, choices, error, problem=problem, location=location) from None
