"""Cassettes: response-cache entries as JSONL files that can be committed and replayed.

The first line is a header (format name and version); each further line is
one entry ``{"key": ..., "value": CachedResponse}``, sorted by key so a
re-recorded cassette diffs cleanly. Values hold text and accounting only:
images appear in keys by hash, and no credential is ever stored.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from pydantic import ValidationError

from lera_flow.cache.store import CachedResponse, ResponseCache
from lera_flow.errors import CacheError, StorageError, UsageError

CASSETTE_FORMAT = "lera-flow-cassette"
CASSETTE_VERSION = 1


def export_cassette(cache: ResponseCache, path: str | os.PathLike[str]) -> int:
    """Write every entry of ``cache`` to ``path``; returns the entry count."""
    from lera_flow.storage import storage_error, write_atomic

    target = Path(path)
    lines = [json.dumps({"format": CASSETTE_FORMAT, "version": CASSETTE_VERSION})]
    lines += [json.dumps({"key": key, "value": value.model_dump()}, sort_keys=True) for key, value in cache.items()]
    try:
        if target.is_dir():
            raise StorageError(f"cannot export to {target}: it is a directory; give a file name, "
                               f"e.g. {target / 'run.cassette.jsonl'}")
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise storage_error(exc, target, doing="export to") from None
    write_atomic(target, "\n".join(lines) + "\n")
    return len(lines) - 1


def read_cassette(path: str | os.PathLike[str]) -> list[tuple[str, CachedResponse]]:
    """Parse a cassette file; a bad line is a ``CacheError`` naming file and line."""
    from lera_flow.yaml_source import describe_file_kind

    source = Path(path)
    if not source.exists():
        raise UsageError(f"no cassette file at {source}")
    if not source.is_file():
        raise UsageError(f"cassette {source} is {describe_file_kind(source.stat().st_mode)}, not a file")
    entries: list[tuple[str, CachedResponse]] = []
    try:
        text = source.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CacheError(f"{source}: not a cassette: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise CacheError(f"cannot read the cassette {source}: {exc.strerror or exc}") from None
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
            if number == 1 and record.get("format") == CASSETTE_FORMAT:
                if record.get("version") != CASSETTE_VERSION:
                    raise CacheError(
                        f"{source}:1: cassette version {record.get('version')} is not supported"
                    )
                continue
            key = record["key"]
            if not (isinstance(key, str) and len(key) == 64):
                raise ValueError("key is not a 64-character sha256")
            entries.append((key, CachedResponse.model_validate(record["value"])))
        except RecursionError:
            raise CacheError(f"{source}:{number}: not a cassette entry (nested too deeply)") from None
        except (ValueError, KeyError, TypeError, AttributeError, ValidationError) as exc:
            raise CacheError(f"{source}:{number}: not a cassette entry ({_first_line(exc)})") from None
    return entries


def _first_line(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0][:200] if text else type(exc).__name__


def import_cassette(cache: ResponseCache, path: str | os.PathLike[str]) -> int:
    """Store every entry of the cassette at ``path`` into ``cache``; returns the count."""
    entries = read_cassette(path)
    for key, value in entries:
        cache.put(key, value)
    return len(entries)
