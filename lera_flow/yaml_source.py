"""Read a YAML file into plain data while remembering where every key and value sits.

``load_yaml_source`` returns a ``YamlSource``: the data (dicts, lists, scalars)
plus the 1-based line/column of each key and value, so later checks can say
``file:line:column``. It rejects tabs in indentation, duplicate keys and
non-scalar keys with a ``ConfigError`` (subclass chosen by the caller).
Turning the data into pydantic models is ``lera_flow.config_models``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from lera_flow.errors import ConfigError, SourceLocation

DataPath = tuple[str | int, ...]
"""Where a value sits in the document: keys and list indexes from the root."""


@dataclass(frozen=True)
class Span:
    """Positions of one entry: its key (None for the root and list items) and its value."""

    key: SourceLocation | None
    value: SourceLocation


@dataclass
class YamlSource:
    """Plain data from one YAML document plus the position of every entry."""

    path: str
    data: Any
    spans: dict[DataPath, Span] = field(default_factory=dict)
    text: str = ""

    def location(self, where: DataPath, at: Literal["key", "value"] = "value") -> SourceLocation:
        """The position of ``where`` (or of its nearest recorded parent)."""
        probe = tuple(where)
        while probe not in self.spans and probe:
            probe = probe[:-1]
        span = self.spans.get(probe)
        if span is None:
            return SourceLocation(self.path, 1, 1)
        if at == "key" and span.key is not None:
            return span.key
        return span.value


def display_path(path: str | os.PathLike[str]) -> str:
    """``path`` relative to the working directory when it lies below it."""
    text = os.fspath(path)
    try:
        rel = os.path.relpath(text)
    except ValueError:  # another drive on Windows
        return text
    return text if rel.startswith("..") else rel


def load_yaml_source(
    path: str | os.PathLike[str], *, error: type[ConfigError] = ConfigError
) -> YamlSource:
    """Read and parse ``path``; every problem is raised as ``error`` with a location."""
    shown = display_path(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error("file not found", location=SourceLocation(shown)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"cannot read file: {exc}", location=SourceLocation(shown)) from None
    return parse_yaml_source(text, shown, error=error)


def parse_yaml_source(text: str, path: str, *, error: type[ConfigError] = ConfigError) -> YamlSource:
    """Parse YAML ``text`` that came from ``path`` (used in messages only)."""
    _reject_tab_indentation(text, path, error)
    try:
        root = _compose(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        if "\t" in problem or "'\\t'" in problem:
            problem = "a tab character is not allowed here; use spaces"
        if exc.problem and exc.context and exc.context_mark is not None:
            where = exc.context_mark
            problem += f" ({exc.context} that starts at line {where.line + 1}, column {where.column + 1})"
        loc = _loc(path, mark) if mark is not None else SourceLocation(path)
        raise error(f"YAML syntax error: {problem}", location=loc) from None
    except yaml.YAMLError as exc:
        raise error(f"YAML syntax error: {exc}", location=SourceLocation(path)) from None
    if root is None:
        raise error("file is empty", location=SourceLocation(path, 1, 1), expected="a YAML mapping")
    source = YamlSource(path=path, data=None, text=text)
    source.spans[()] = Span(None, _loc(path, root.start_mark))
    source.data = _Builder(source, error).build(root, ())
    return source


_FAST_LOADER = getattr(yaml, "CSafeLoader", None)


def _compose(text: str) -> Node | None:
    """Compose with libyaml when present (fast); on any error, re-parse in pure
    Python so the message and position are the same with or without libyaml."""
    if _FAST_LOADER is not None:
        try:
            return yaml.compose(text, Loader=_FAST_LOADER)
        except yaml.YAMLError:
            pass
    return yaml.compose(text, Loader=yaml.SafeLoader)


def _reject_tab_indentation(text: str, path: str, error: type[ConfigError]) -> None:
    for number, line in enumerate(text.splitlines(), start=1):
        indent = line[: len(line) - len(line.lstrip(" \t"))]
        if "\t" in indent:
            raise error(
                "tab character in indentation",
                location=SourceLocation(path, number, indent.index("\t") + 1),
                expected="spaces (YAML does not allow tabs for indentation)",
            )


def _loc(path: str, mark: yaml.Mark) -> SourceLocation:
    return SourceLocation(path, mark.line + 1, mark.column + 1)


class _Builder:
    """Walks composed nodes into plain data, recording spans and checking keys."""

    def __init__(self, source: YamlSource, error: type[ConfigError]) -> None:
        self.source = source
        self.error = error
        self.constructor = SafeConstructor()

    def build(self, node: Node, where: DataPath) -> Any:
        if isinstance(node, MappingNode):
            return self._mapping(node, where)
        if isinstance(node, SequenceNode):
            items = []
            for index, child in enumerate(node.value):
                self.source.spans[where + (index,)] = Span(None, self._at(child))
                items.append(self.build(child, where + (index,)))
            return items
        try:
            return self.constructor.construct_object(node, deep=True)
        except yaml.YAMLError as exc:
            raise self.error(f"bad value: {exc}", location=self._at(node)) from None

    def _mapping(self, node: MappingNode, where: DataPath) -> dict[str, Any]:
        result: dict[str, Any] = {}
        first_seen: dict[str, SourceLocation] = {}
        for key_node, value_node in node.value:
            key_at = self._at(key_node)
            if not isinstance(key_node, ScalarNode):
                raise self.error("a key must be a plain name", location=key_at, expected="a string key")
            if key_node.tag == "tag:yaml.org,2002:merge":
                raise self.error("merge keys ('<<') are not supported", location=key_at)
            key = str(key_node.value)
            if key in first_seen:
                before = first_seen[key]
                raise self.error(
                    f"duplicate key {key!r} (first defined at line {before.line})",
                    location=key_at,
                    expected="each key once per mapping",
                )
            first_seen[key] = key_at
            self.source.spans[where + (key,)] = Span(key_at, self._at(value_node))
            result[key] = self.build(value_node, where + (key,))
        return result

    def _at(self, node: Node) -> SourceLocation:
        return _loc(self.source.path, node.start_mark)
