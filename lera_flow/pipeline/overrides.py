"""Apply ``--set KEY=VALUE`` overrides to a pipeline file's data before validation.

``stages.look.model=openai/gpt-4o`` or ``action_schema=virtualhome``: the key
is a dotted path checked against the pipeline model (did-you-mean for typos),
the value is read as a YAML scalar. Errors cite the ``--set`` argument itself
as their location, since the value did not come from the file.
"""

from __future__ import annotations

from typing import Any, Iterable

import yaml

from lera_flow.errors import PipelineError, SourceLocation, UsageError
from lera_flow.located_validation import fields_at, type_at
from lera_flow.lookup import closest
from lera_flow.pipeline.pipeline_spec import PipelineSpec
from lera_flow.yaml_source import DataPath, Span, YamlSource, check_structure


def apply_overrides(source: YamlSource, overrides: Iterable[str]) -> None:
    """Set each ``KEY=VALUE`` in ``source.data`` (in place), recording its origin."""
    for text in overrides:
        _apply_one(source, text)


def _parse_value(raw: str, where: str) -> Any:
    if not raw.strip():
        return ""
    try:
        check_structure(raw, where, PipelineError)
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        return raw
    return raw if value is None and raw.strip() not in ("null", "~") else value


def _apply_one(source: YamlSource, text: str) -> None:
    key, sep, raw = text.partition("=")
    parts = [p for p in key.strip().split(".")]
    if not sep or not key.strip() or any(not p for p in parts):
        raise UsageError(
            f"--set {text!r}: expected KEY=VALUE with a dotted key, e.g. stages.look.model=openai/gpt-4o"
        )
    where = SourceLocation(f"--set {text}")
    if not isinstance(source.data, dict):
        return  # the file itself is wrong; validation reports it
    node: Any = source.data
    path: DataPath = ()
    for index, part in enumerate(parts):
        last = index == len(parts) - 1
        if not isinstance(node, dict):
            raise PipelineError(
                f"cannot set {key!r}: {'.'.join(parts[:index])} is a single value, not a mapping",
                location=where,
            )
        allowed = fields_at(PipelineSpec, path)
        if allowed is not None and part not in allowed:
            raise PipelineError(
                f"unknown key {part!r} in override {key!r}",
                location=where,
                expected="one of " + ", ".join(allowed),
                suggestion=closest(part, allowed),
            )
        if allowed is None and part not in node and not _free_mapping(path):
            raise PipelineError(
                f"override {key!r} names {part!r}, which the pipeline does not have",
                location=where,
                expected="one of " + ", ".join(map(str, node)),
                suggestion=closest(part, map(str, node)),
            )
        path = path + (part,)
        if last:
            node[part] = _parse_value(raw, f"--set {text}")
        else:
            node = node.setdefault(part, {})
        source.spans[path] = Span(where, where)


def _free_mapping(path: DataPath) -> bool:
    """True where new keys may be added (a mapping of plain strings, like ``inputs``)."""
    tp = type_at(PipelineSpec, path)
    return getattr(tp, "__origin__", None) is dict and getattr(tp, "__args__", (None, None))[1] is str
