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
from lera_flow.errors import CacheError, UsageError

CASSETTE_FORMAT = "lera-flow-cassette"
CASSETTE_VERSION = 1


def export_cassette(cache: ResponseCache, path: str | os.PathLike[str]) -> int:
    """Write every entry of ``cache`` to ``path``; returns the entry count."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + ".tmp")
    count = 0
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(json.dumps({"format": CASSETTE_FORMAT, "version": CASSETTE_VERSION}) + "\n")
        for key, value in cache.items():
            fh.write(json.dumps({"key": key, "value": value.model_dump()}, sort_keys=True) + "\n")
            count += 1
    os.replace(tmp, target)
    return count


def read_cassette(path: str | os.PathLike[str]) -> list[tuple[str, CachedResponse]]:
    """Parse a cassette file; a bad line is a ``CacheError`` naming file and line."""
    source = Path(path)
    if not source.is_file():
        raise UsageError(f"no cassette file at {source}")
    entries: list[tuple[str, CachedResponse]] = []
    with open(source, encoding="utf-8") as fh:
        for number, line in enumerate(fh, start=1):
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
            except (ValueError, KeyError, TypeError, AttributeError, ValidationError) as exc:
                raise CacheError(f"{source}:{number}: not a cassette entry ({exc})") from exc
    return entries


def import_cassette(cache: ResponseCache, path: str | os.PathLike[str]) -> int:
    """Store every entry of the cassette at ``path`` into ``cache``; returns the count."""
    entries = read_cassette(path)
    for key, value in entries:
        cache.put(key, value)
    return len(entries)
