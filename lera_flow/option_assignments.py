"""``KEY=VALUE`` options from the command line, validated by a pydantic options model.

``--env-opt`` and ``--agent-opt`` (and any later ``*-opt`` flag) go through
``parse_assignments``: an unknown key gets the list of known ones and a
did-you-mean, a bad value gets pydantic's reason and the option's description.
``describe_options`` lists a model's options for ``lera-flow envs``.
"""

from __future__ import annotations

import typing
from typing import Any, Iterable, Mapping, TypeVar

from pydantic import BaseModel, ValidationError

from lera_flow.errors import UsageError
from lera_flow.lookup import not_found

M = TypeVar("M", bound=BaseModel)


def split_assignment(pair: str, flag: str) -> tuple[str, str]:
    """``'drop_places=1'`` -> ``('drop_places', '1')``; anything else is a ``UsageError``."""
    key, sep, value = pair.partition("=")
    key = key.strip()
    if not sep or not key:
        raise UsageError(f"{flag} {pair!r}: expected KEY=VALUE, e.g. {flag} drop_probability=1")
    return key, value.strip()


def parse_assignments(
    pairs: Iterable[str],
    model: type[M],
    *,
    flag: str,
    owner: str,
    base: Mapping[str, Any] | None = None,
    base_labels: Mapping[str, str] | None = None,
) -> M:
    """Validate ``KEY=VALUE`` strings (on top of ``base``) into ``model``.

    ``base_labels`` says how a ``base`` value was given (``'--max-replans -1'``), for messages.

    Values stay strings; pydantic's lax mode turns ``'1'`` into an int or a
    float and ``'true'``/``'false'`` into a bool, as the field's type asks.
    ``owner`` names whose options these are in messages ("environment 'tabletop'").
    """
    values: dict[str, Any] = dict(base or {})
    given: dict[str, str] = dict(base_labels or {})
    known = option_names(model)
    for pair in pairs:
        key, value = split_assignment(pair, flag)
        if key not in known:
            raise not_found("option", key, known, problem=f"{flag} {pair}: {owner} has no option {key!r}")
        if key in given:
            raise UsageError(f"{flag} {key} is given twice ({given[key]} and {pair}); keep one")
        given[key] = f"{flag} {pair}"
        values[key] = None if value.lower() in ("none", "null") and _accepts_none(model, key) else value
    return validate_options(values, model, flag=flag, owner=owner, given=given)


def validate_options(
    values: Mapping[str, Any],
    model: type[M],
    *,
    flag: str,
    owner: str,
    given: Mapping[str, str] | None = None,
) -> M:
    """``model.model_validate(values)`` with the first problem as a one-line ``UsageError``."""
    try:
        return model.model_validate(dict(values))
    except ValidationError as exc:
        error = exc.errors(include_url=False)[0]
        key = str(error["loc"][0]) if error["loc"] else ""
        shown = (given or {}).get(key, f"{flag} {key}={values.get(key)!r}" if key else flag)
        message = str(error["msg"])
        message = message[:1].lower() + message[1:]
        field = model.model_fields.get(key)
        about = f" ({key}: {field.description})" if field is not None and field.description else ""
        if error["type"] == "extra_forbidden":
            raise not_found("option", key, option_names(model), problem=f"{shown}: {owner} has no option {key!r}") from None
        raise UsageError(f"{shown}: {message}{about}") from None


def validate_flags(values: Mapping[str, Any], model: type[M], flags: Mapping[str, str]) -> M:
    """``model`` from command-line values; the first problem is a ``UsageError`` that
    names the flag (``flags``: field -> flag) and the value given."""
    try:
        return model.model_validate(dict(values))
    except ValidationError as exc:
        error = exc.errors(include_url=False)[0]
        key = str(error["loc"][0]) if error["loc"] else ""
        message = str(error["msg"])
        message = message[:1].lower() + message[1:]
        value = _short(error.get("input"))
        raise UsageError(f"{flags.get(key, key)} {value}: {message}") from None


def _short(value: Any, limit: int = 40) -> str:
    text = str(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def option_names(model: type[BaseModel]) -> list[str]:
    return [name for name, field in model.model_fields.items() if not field.exclude]


def _accepts_none(model: type[BaseModel], key: str) -> bool:
    annotation = model.model_fields[key].annotation
    return type(None) in typing.get_args(annotation)


class OptionInfo(BaseModel):
    """One row of an options table (``lera-flow envs``)."""

    name: str
    type: str
    default: Any
    description: str


def describe_options(model: type[BaseModel]) -> list[OptionInfo]:
    """The options of ``model``: name, type, default and description, in field order."""
    rows = []
    for name, field in model.model_fields.items():
        if field.exclude:
            continue
        rows.append(
            OptionInfo(
                name=name,
                type=_type_name(field.annotation),
                default=field.get_default(call_default_factory=True),
                description=field.description or "",
            )
        )
    return rows


def _type_name(annotation: Any) -> str:
    origin = typing.get_origin(annotation)
    if origin is typing.Literal:
        return "|".join(str(a) for a in typing.get_args(annotation))
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    if origin is not None and args and len(args) < len(typing.get_args(annotation)):
        return _type_name(args[0]) + " or none"
    return getattr(annotation, "__name__", str(annotation))
