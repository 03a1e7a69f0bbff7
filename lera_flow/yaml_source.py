"""Read a YAML file into plain data while remembering where every key and value sits.

``load_yaml_source`` returns a ``YamlSource``: the data (dicts, lists, scalars)
plus the 1-based line/column of each key and value, so later checks can say
``file:line:column``. It rejects tabs in indentation, duplicate keys,
non-scalar keys, aliases, nesting deeper than ``MAX_DEPTH`` and files over
``MAX_BYTES`` with a ``ConfigError`` (subclass chosen by the caller), before
anything recursive runs. Data files (``DATA_LIMITS``) may be larger and use
aliases; their values are counted while parsing and what aliases expand to is
counted on the composed nodes before anything is built (no "billion laughs").
Turning the data into pydantic models is ``lera_flow.located_validation``.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from lera_flow.errors import ConfigError, SourceLocation
from lera_flow.units import human_bytes

MAX_BYTES = 2 * 1024 * 1024
"""Largest configuration file read (pipelines and stage specs are a few kB)."""
MAX_DEPTH = 50
"""Deepest nesting of mappings and lists accepted."""


@dataclass(frozen=True)
class YamlLimits:
    """What one kind of file may hold: size, nesting, and whether aliases may be expanded
    (then at most ``max_values`` values in all, so an alias bomb stops early)."""

    max_bytes: int = MAX_BYTES
    max_depth: int = MAX_DEPTH
    aliases: bool = False
    max_values: int = 1_000_000


CONFIG_LIMITS = YamlLimits()
"""Pipelines, stage specs, action schemas, hints: small, hand-written, no aliases."""
DATA_LIMITS = YamlLimits(max_bytes=256 * 1024 * 1024, max_depth=100, aliases=True, max_values=5_000_000)
"""Task files with scene graphs: large, and anchors/aliases to reuse a graph are allowed."""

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
    text = read_config_text(path, error=error)
    return parse_yaml_source(text, shown, error=error)


def read_config_text(path: str | os.PathLike[str], *, error: type[ConfigError] = ConfigError,
                     max_bytes: int = MAX_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes``; anything else is ``error``."""
    shown = SourceLocation(display_path(path))
    target = Path(path)
    try:
        info = target.stat()
    except FileNotFoundError:
        raise error("file not found", location=shown) from None
    except OSError as exc:
        raise error(f"cannot read file: {exc.strerror or exc}", location=shown) from None
    if not stat.S_ISREG(info.st_mode):
        raise error(f"is {describe_file_kind(info.st_mode)}, not a regular file", location=shown)
    if info.st_size > max_bytes:
        raise error(f"file is {human_bytes(info.st_size)}; the limit is {human_bytes(max_bytes)}", location=shown)
    try:
        with target.open("rb") as handle:
            data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"cannot read file: {exc.strerror or exc}", location=shown) from None
    if len(data) > max_bytes:
        raise error(f"file is over the limit of {human_bytes(max_bytes)}", location=shown)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"not UTF-8 text (byte {exc.start} cannot be decoded)", location=shown) from None


def describe_file_kind(mode: int) -> str:
    """``'a directory'``, ``'a FIFO'``, ... for an ``st_mode`` that is not a regular file."""
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def parse_yaml_source(text: str, path: str, *, error: type[ConfigError] = ConfigError,
                      limits: YamlLimits = CONFIG_LIMITS) -> YamlSource:
    """Parse YAML ``text`` that came from ``path`` (used in messages only)."""
    _reject_tab_indentation(text, path, error)
    if len(text.encode("utf-8", "surrogatepass")) > limits.max_bytes:
        raise error(f"text is over the limit of {human_bytes(limits.max_bytes)}", location=SourceLocation(path))
    try:
        has_aliases = check_structure(text, path, error, limits)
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
        hint = _indentation_hint(text, mark.line) if mark is not None and _INDENTATION_PROBLEM.search(problem) else ""
        raise error(f"YAML syntax error: {problem}{hint}", location=loc) from None
    except yaml.YAMLError as exc:
        raise error(f"YAML syntax error: {exc}", location=SourceLocation(path)) from None
    if root is None:
        raise error("file is empty", location=SourceLocation(path, 1, 1), expected="a YAML mapping")
    if has_aliases:
        _check_expansion(root, path, error, limits)
    source = YamlSource(path=path, data=None, text=text)
    source.spans[()] = Span(None, _loc(path, root.start_mark))
    source.data = _Builder(source, error, limits).build(root, ())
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


def check_structure(text: str, path: str, error: type[ConfigError], limits: YamlLimits = CONFIG_LIMITS) -> bool:
    """Refuse aliases (unless ``limits`` allow them), deep nesting and more than
    ``limits.max_values`` values by reading parser events (no recursion, no expansion),
    so neither a "billion laughs" file nor a 5000-deep or 100 MB one gets further.
    Returns whether the text has aliases (their expansion is counted after composing)."""
    loader = _FAST_LOADER or yaml.SafeLoader
    depth = 0
    max_depth = limits.max_depth
    values = 0
    aliases = False
    open_collections: list[str] = []
    """Per open collection: "seq", or for a mapping what its next node is ("key" or "value")."""
    for event in yaml.parse(text, Loader=loader):
        if isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1
            open_collections.pop()
            continue
        if not isinstance(event, _NODE_EVENTS):
            continue
        role = open_collections[-1] if open_collections else "seq"
        if role != "seq":
            open_collections[-1] = "value" if role == "key" else "key"
        if isinstance(event, yaml.AliasEvent):
            aliases = True
            if not limits.aliases:
                raise error(
                    f"alias '*{event.anchor}' is not supported",
                    location=_loc(path, event.start_mark),
                    expected="plain values (lera-flow files do not use YAML anchors and aliases)",
                )
        if role != "key":
            values += 1
            if values > limits.max_values:
                raise error(f"the file holds more than {limits.max_values:,} values",
                            location=_loc(path, event.start_mark), expected="a smaller file")
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > max_depth:
                raise error(
                    f"nesting is deeper than {max_depth} levels",
                    location=_loc(path, event.start_mark),
                    expected=f"at most {max_depth} nested mappings or lists",
                )
            open_collections.append("key" if isinstance(event, yaml.MappingStartEvent) else "seq")
    return aliases


_NODE_EVENTS = (yaml.ScalarEvent, yaml.AliasEvent, yaml.MappingStartEvent, yaml.SequenceStartEvent)


def _check_expansion(root: Node, path: str, error: type[ConfigError], limits: YamlLimits) -> None:
    """Refuse a document whose aliases expand to more than ``limits.max_values`` values, or
    that contains itself, by counting on the composed graph (each node once, no expansion):
    an alias bomb of a few hundred bytes is refused at once."""
    sizes: dict[int, int] = {}
    entered: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, finished = stack.pop()
        key = id(node)
        if finished:
            sizes[key] = total = 1 + sum(sizes[id(child)] for child in _children(node))
            if total > limits.max_values:
                raise error(f"the file expands to more than {limits.max_values:,} values "
                            "(aliases repeat what they point at)", location=_loc(path, node.start_mark))
            continue
        if key in sizes:
            continue
        if key in entered:
            raise error("an alias refers to a value that contains it", location=_loc(path, node.start_mark))
        entered.add(key)
        stack.append((node, True))
        stack.extend((child, False) for child in _children(node))


def _children(node: Node) -> list[Node]:
    """What ``_Builder`` builds below ``node``: a mapping's values, a list's items."""
    if isinstance(node, MappingNode):
        return [value for _, value in node.value]
    if isinstance(node, SequenceNode):
        return list(node.value)
    return []


_INDENTATION_PROBLEM = re.compile(r"did not find expected key|mapping values are not allowed|"
                                  r"expected <block end>|could not find expected ':'")


def _indentation_hint(text: str, line_index: int) -> str:
    """``; check the indentation: ...`` naming this line's indent and the line above's."""
    lines = text.splitlines()
    if not 0 <= line_index < len(lines):
        return ""
    here = lines[line_index]
    above_index = next((i for i in range(line_index - 1, -1, -1)
                        if lines[i].strip() and not lines[i].lstrip().startswith("#")), None)
    indent = len(here) - len(here.lstrip(" "))
    if above_index is None:
        return f"; check the indentation: this line is indented by {indent} spaces"
    above = lines[above_index]
    above_indent = len(above) - len(above.lstrip(" "))
    return (f"; check the indentation: line {line_index + 1} is indented by {indent} spaces, "
            f"line {above_index + 1} above ({above.strip()[:40]!r}) by {above_indent}")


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

    def __init__(self, source: YamlSource, error: type[ConfigError], limits: YamlLimits = CONFIG_LIMITS) -> None:
        self.source = source
        self.error = error
        self.constructor = SafeConstructor()
        self.limits = limits
        self.values = 0
        self.active: set[int] = set()
        """Nodes being built: meeting one again is an alias that contains itself."""

    def build(self, node: Node, where: DataPath) -> Any:
        self.values += 1
        if self.values > self.limits.max_values:
            raise self.error(f"the file expands to more than {self.limits.max_values:,} values "
                             "(aliases repeat what they point at)", location=self._at(node))
        if isinstance(node, (MappingNode, SequenceNode)):
            if id(node) in self.active:
                raise self.error("an alias refers to a value that contains it", location=self._at(node))
            self.active.add(id(node))
            try:
                return self._mapping(node, where) if isinstance(node, MappingNode) else self._sequence(node, where)
            finally:
                self.active.discard(id(node))
        return self._scalar(node)

    def _sequence(self, node: SequenceNode, where: DataPath) -> list[Any]:
        items = []
        for index, child in enumerate(node.value):
            self.source.spans[where + (index,)] = Span(None, self._at(child))
            items.append(self.build(child, where + (index,)))
        return items

    def _scalar(self, node: Node) -> Any:
        try:
            return self.constructor.construct_object(node, deep=True)
        except yaml.YAMLError as exc:
            raise self.error(f"bad value: {exc}", location=self._at(node)) from None
        except ValueError:  # e.g. an integer of more than 4300 digits
            shown = str(node.value)
            shown = shown if len(shown) <= 40 else f"{shown[:20]}... ({len(shown)} characters)"
            raise self.error(f"bad value {shown}: too large to read", location=self._at(node)) from None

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
