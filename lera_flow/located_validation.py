"""Validate located YAML data into a pydantic model, with errors users can act on.

``parse_model`` runs pydantic on a ``YamlSource`` and turns the first
validation error (in file order) into a ``ConfigError`` at the offending key
or value (every one of them in its ``problems`` when there are several), with what was expected and a did-you-mean for misspelled keys and
choices. ``type_at`` / ``fields_at`` walk a model's annotations by data path.
"""

from __future__ import annotations

import copy
import types
import typing
from typing import Any, Iterable, Literal, TypeVar, Union

from pydantic import BaseModel, ValidationError

from lera_flow.errors import ConfigError, SourceLocation
from lera_flow.lookup import closest
from lera_flow.yaml_source import DataPath, YamlSource

M = TypeVar("M", bound=BaseModel)


def dotted(where: DataPath) -> str:
    """``('stages', 'look', 'model')`` -> ``stages.look.model``; list indexes as ``[0]``."""
    out = ""
    for part in where:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def short_repr(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _unwrap_optional(tp: Any) -> Any:
    origin = typing.get_origin(tp)
    if origin in (Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return _unwrap_optional(args[0])
    if origin is typing.Annotated:
        return _unwrap_optional(typing.get_args(tp)[0])
    return tp


def type_at(model: type[BaseModel], where: DataPath) -> Any:
    """The annotation of the value at ``where`` inside ``model`` (None if unknown)."""
    current: Any = model
    for part in where:
        current = _unwrap_optional(current)
        if isinstance(current, type) and issubclass(current, BaseModel):
            info = current.model_fields.get(str(part))
            if info is None:
                return None
            current = info.annotation
            continue
        origin = typing.get_origin(current)
        args = typing.get_args(current)
        if origin is dict and len(args) == 2:
            current = args[1]
        elif origin in (list, tuple, set, frozenset) and args:
            current = args[0]
        else:
            return None
    return _unwrap_optional(current)


def fields_at(model: type[BaseModel], where: DataPath) -> list[str] | None:
    """Field names accepted in the mapping at ``where`` (None: any key is accepted)."""
    tp = type_at(model, where)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [name for name, f in tp.model_fields.items() if not f.exclude]
    return None


def literal_choices(model: type[BaseModel], where: DataPath) -> list[str]:
    tp = type_at(model, where)
    if typing.get_origin(tp) is Literal:
        return [str(a) for a in typing.get_args(tp)]
    return []


def parse_model(source: YamlSource, model: type[M], *, error: type[ConfigError]) -> M:
    """Validate ``source.data`` as ``model``; raise ``error`` at the first problem."""
    if not isinstance(source.data, dict):
        raise error(
            "the file must be a mapping of keys to values",
            location=source.location(()),
            got=type(source.data).__name__,
            expected=f"a {model.__name__} mapping",
        )
    excluded = [name for name, f in model.model_fields.items() if f.exclude]
    for name in excluded:
        if name in source.data:
            raise unknown_key(source, model, (name,), error)
    try:
        return model.model_validate(source.data)
    except ValidationError as exc:
        raise located_error(source, model, exc, error) from None


def unknown_key(
    source: YamlSource, model: type[BaseModel], where: DataPath, error: type[ConfigError]
) -> ConfigError:
    allowed = fields_at(model, where[:-1]) or []
    location = source.location(where, at="key")
    return error(
        f"unknown key {str(where[-1])!r}" + (f" in {dotted(where[:-1])}" if where[:-1] else ""),
        location=location,
        got=_split_text_hint(source, where, location),
        expected="one of " + ", ".join(allowed),
        suggestion=closest(str(where[-1]), allowed),
    )


def _split_text_hint(source: YamlSource, where: DataPath, location: SourceLocation) -> str | None:
    """A note for the commonest cause of a key with spaces and no value: an unquoted comma
    inside ``{...}`` (``{description: what it does, from the schema}``) starts a new key."""
    key = str(where[-1])
    parent: Any = source.data
    for part in where[:-1]:
        try:
            parent = parent[part]
        except (KeyError, IndexError, TypeError):
            return None
    lines = source.text.splitlines()
    number = location.line or 0
    line = lines[number - 1] if 0 < number <= len(lines) else ""
    if " " in key and isinstance(parent, dict) and parent.get(key) is None and "{" in line:
        return "text cut at a comma: inside { } a comma ends the value, so quote text that has commas"
    return None


def located_error(
    source: YamlSource, model: type[BaseModel], exc: ValidationError, error: type[ConfigError]
) -> ConfigError:
    """The ``ConfigError`` for the first (in file order) of pydantic's errors."""
    errors = exc.errors(include_url=False)
    # A misspelled key shows up twice (unknown + missing): keep only the unknown one.
    explained = set()
    for e in errors:
        if e["type"] == "extra_forbidden":
            where = _data_path(e["loc"])
            hint = closest(str(where[-1]), fields_at(model, where[:-1]) or [])
            explained.add(where[:-1] + (hint,))
    errors = [e for e in errors if not (e["type"] == "missing" and _data_path(e["loc"]) in explained)]
    problems = [_one(source, model, e, error) for e in errors]
    problems.sort(key=lambda p: (p.problem.startswith("missing required key"), _order(p.location)))
    if len(problems) == 1:
        return problems[0]
    first = copy.copy(problems[0])  # the problems stay as they are; only the summary counts the others
    first.problem += f" [and {len(problems) - 1} more problem(s) in this file; lera-flow validate shows them all]"
    first.args = (first._format(),)
    first.problems = tuple(problems)
    return first


def _order(loc: SourceLocation | None) -> tuple[int, int]:
    if loc is None or loc.line is None:
        return (0, 0)
    return (loc.line, loc.column or 0)


def _data_path(raw: tuple[Any, ...]) -> DataPath:
    return tuple(p for p in raw if isinstance(p, (str, int)))


def _one(
    source: YamlSource, model: type[BaseModel], err: Any, error: type[ConfigError]
) -> ConfigError:
    where = _data_path(err["loc"])
    kind = err["type"]
    if kind == "extra_forbidden":
        return unknown_key(source, model, where, error)
    if kind == "missing":
        field = where[-1]
        parent = where[:-1]
        return error(
            f"missing required key {field!r}" + (f" in {dotted(parent)}" if parent else ""),
            location=source.location(parent, at="key"),
            expected=f"a value for {field!r}",
        )
    message = str(err["msg"])
    message = message[:1].lower() + message[1:]
    suggestion = None
    if kind == "literal_error":
        suggestion = closest(str(err.get("input")), literal_choices(model, where))
    return error(
        f"{dotted(where)}: {message}",
        location=source.location(where, at="value"),
        got=short_repr(err.get("input")),
        suggestion=suggestion,
    )
