"""Cassettes: response-cache entries as JSONL files that can be committed and replayed.

The first line is a header (format name and version); each further line is
one entry ``{"key": ..., "value": CachedResponse}``, sorted by key so a
re-recorded cassette diffs cleanly. Each value carries the call's full
``CallIdentity`` and its key must be that identity's hash. Values hold text
and accounting only: images appear by hash, and no credential is ever stored.
An import checks every entry (and every conflict with the cache) before it
writes any; an export writes only a new path or a regular file.
"""

from __future__ import annotations

import json
import os
import re
import stat
from pathlib import Path
from typing import Any, BinaryIO, Iterator

from pydantic import ValidationError

from lera_flow.cache.response_store import CachedResponse, ResponseCache
from lera_flow.errors import CacheError, StorageError, UsageError

CASSETTE_FORMAT = "lera-flow-cassette"
CASSETTE_VERSION = 2
"""2: every entry carries its call's full identity (address and sample included)."""
MAX_LINE_BYTES = 8 * 1024 * 1024
"""Longest cassette line read (an entry is a model answer plus its identity: kilobytes)."""
_KEY = re.compile(r"[0-9a-f]{64}")


def export_cassette(cache: ResponseCache, path: str | os.PathLike[str]) -> int:
    """Write every entry of ``cache`` to ``path``; returns the entry count."""
    from lera_flow.atomic_files import storage_error, write_atomic

    target = Path(path)
    lines = [json.dumps({"format": CASSETTE_FORMAT, "version": CASSETTE_VERSION})]
    lines += [json.dumps({"key": key, "value": value.model_dump(mode="json")}, sort_keys=True)
              for key, value in cache.items()]
    try:
        kind = _kind_of(target)
        if kind is not None:
            raise StorageError(f"cannot export to {target}: it is {kind}; give a new file name or a regular "
                               f"file, e.g. {target.parent / 'run.cassette.jsonl'}")
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise storage_error(exc, target, doing="export to") from None
    write_atomic(target, "\n".join(lines) + "\n")
    return len(lines) - 1


def _kind_of(target: Path) -> str | None:
    """What ``target`` is when it is neither absent nor a regular file (a link is never followed)."""
    from lera_flow.yaml_source import describe_file_kind

    try:
        mode = target.lstat().st_mode
    except FileNotFoundError:
        return None
    if stat.S_ISREG(mode):
        return None
    return "a symbolic link" if stat.S_ISLNK(mode) else describe_file_kind(mode)


def _lines(handle: BinaryIO, source: Path) -> Iterator[tuple[int, str]]:
    """Numbered lines of ``handle``, each bounded by ``MAX_LINE_BYTES`` and strict UTF-8."""
    number = 0
    while True:
        raw = handle.readline(MAX_LINE_BYTES + 1)
        if not raw:
            return
        number += 1
        if len(raw) > MAX_LINE_BYTES:
            raise CacheError(f"{source}:{number}: not a cassette entry (longer than "
                             f"{MAX_LINE_BYTES // (1024 * 1024)} MiB)")
        try:
            yield number, raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise CacheError(f"{source}:{number}: not a cassette: not UTF-8 text (byte {exc.start})") from None


def _object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object that names no key twice."""
    out: dict[str, Any] = {}
    for name, value in pairs:
        if name in out:
            raise ValueError(f"the key {name!r} appears twice in one object")
        out[name] = value
    return out


def _check_header(record: Any, source: Path) -> None:
    if not (isinstance(record, dict) and record.get("format") == CASSETTE_FORMAT):
        raise CacheError(f"{source}:1: not a cassette: the first line must be the header "
                         f'{{"format": "{CASSETTE_FORMAT}", "version": {CASSETTE_VERSION}}}')
    version = record.get("version")
    if version != CASSETTE_VERSION:
        raise CacheError(
            f"{source}:1: cassette format version {version!r} is not supported (this lera-flow reads "
            f"version {CASSETTE_VERSION}, whose entries carry the full call identity); re-record it"
        )


def _entry(record: Any) -> tuple[str, CachedResponse]:
    if not isinstance(record, dict) or set(record) != {"key", "value"}:
        raise ValueError('an entry is an object with exactly "key" and "value"')
    key = record["key"]
    if not (isinstance(key, str) and _KEY.fullmatch(key)):
        raise ValueError("key is not a 64-character lower-case hex sha256")
    value = CachedResponse.model_validate(record["value"])
    if value.identity is None:
        raise ValueError("the entry carries no call identity")
    if value.identity.key() != key:
        raise ValueError("key is not the hash of the entry's identity")
    return key, value


def read_cassette(path: str | os.PathLike[str]) -> list[tuple[str, CachedResponse]]:
    """Parse and check a cassette file; a bad line is a ``CacheError`` naming file and line."""
    from lera_flow.yaml_source import describe_file_kind

    source = Path(path)
    if not source.exists():
        raise UsageError(f"no cassette file at {source}")
    if not source.is_file():
        raise UsageError(f"cassette {source} is {describe_file_kind(source.stat().st_mode)}, not a file")
    entries: list[tuple[str, CachedResponse]] = []
    seen: dict[str, int] = {}
    header = False
    try:
        with source.open("rb") as handle:
            for number, line in _lines(handle, source):
                if not line.strip():
                    continue
                try:
                    record = json.loads(line, object_pairs_hook=_object)
                    if number == 1:
                        _check_header(record, source)
                        header = True
                        continue
                    key, value = _entry(record)
                    _check_text(value)
                except CacheError:
                    raise
                except RecursionError:
                    raise CacheError(f"{source}:{number}: not a cassette entry (nested too deeply)") from None
                except (ValueError, KeyError, TypeError, AttributeError, ValidationError) as exc:
                    raise CacheError(f"{source}:{number}: not a cassette entry ({_first_line(exc)})") from None
                if key in seen:
                    raise CacheError(f"{source}:{number}: key {key} already appears on line {seen[key]}")
                seen[key] = number
                entries.append((key, value))
    except OSError as exc:
        raise CacheError(f"cannot read the cassette {source}: {exc.strerror or exc}") from None
    if not header:
        raise CacheError(f"{source}:1: not a cassette: the first line must be the header "
                         f'{{"format": "{CASSETTE_FORMAT}", "version": {CASSETTE_VERSION}}}')
    return entries


def _check_text(value: CachedResponse) -> None:
    """Every string of the entry is storable (a JSON escape can name a lone surrogate)."""
    from pydantic_core import PydanticSerializationError

    try:
        value.model_dump_json()
    except PydanticSerializationError:
        raise ValueError("a string holds a lone surrogate (not valid Unicode)") from None


def _first_line(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0][:200] if text else type(exc).__name__


def import_cassette(cache: ResponseCache, path: str | os.PathLike[str], *, overwrite: bool = False) -> int:
    """Store every entry of the cassette at ``path`` into ``cache``; returns the count written.

    Nothing is written unless every entry is valid; an entry whose key the cache holds
    with another answer is a conflict, refused unless ``overwrite``."""
    entries = read_cassette(path)
    new: list[tuple[str, CachedResponse]] = []
    conflicts: list[str] = []
    for key, value in entries:
        old = cache.get(key) if key in cache else None  # (a lookup of a new key would count as a miss)
        if old is None:
            new.append((key, value))
        elif _answer(old) != _answer(value):
            conflicts.append(key)
            if overwrite:
                new.append((key, value))
    if conflicts and not overwrite:
        raise CacheError(
            f"{path}: {len(conflicts)} entries would replace different answers already in {cache.directory} "
            f"(first key {conflicts[0]}); nothing was imported. Add --overwrite to replace them"
        )
    for key, value in new:
        cache.put(key, value)
    return len(new)


def _answer(value: CachedResponse) -> tuple[Any, ...]:
    """What a replay gives back from an entry (timestamps and latency aside)."""
    return (value.text, value.outcome, value.model_id, value.prompt_tokens, value.completion_tokens,
            value.cost_usd)
