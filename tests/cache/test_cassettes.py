"""Cassettes: JSONL export/import round trip and readable errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lera_flow.cache import CachedResponse, ResponseCache, export_cassette, import_cassette
from lera_flow.errors import CacheError


def test_export_import_round_trip_is_sorted_and_stable(tmp_path: Path) -> None:
    source = ResponseCache(tmp_path / "a", "record")
    for key in ("f" * 64, "0" * 64, "9" * 64):
        source.put(key, CachedResponse(text=f"t{key[0]}", provider="openai", model="openai/x", cost_usd=None))
    cassette = tmp_path / "cassette.jsonl"
    assert export_cassette(source, cassette) == 3
    lines = cassette.read_text().splitlines()
    assert json.loads(lines[0])["format"] == "lera-flow-cassette"
    assert [json.loads(line)["key"][0] for line in lines[1:]] == ["0", "9", "f"]
    target = ResponseCache(tmp_path / "b", "replay")
    assert import_cassette(target, cassette) == 3
    assert dict(target.items()) == dict(source.items())
    again = tmp_path / "again.jsonl"
    export_cassette(target, again)
    assert again.read_bytes() == cassette.read_bytes()


def test_a_bad_line_names_file_and_line(tmp_path: Path) -> None:
    cassette = tmp_path / "bad.jsonl"
    cassette.write_text('{"format": "lera-flow-cassette", "version": 1}\n{"key": "short", "value": {}}\n')
    with pytest.raises(CacheError, match=r"bad.jsonl:2"):
        import_cassette(ResponseCache(tmp_path / "c", "record"), cassette)
