"""Cassettes: JSONL export/import round trip, every entry checked before any is written."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from lera_flow.cache import CachedResponse, ResponseCache, export_cassette, import_cassette
from lera_flow.cache.cassettes import CASSETTE_VERSION, MAX_LINE_BYTES
from lera_flow.cache.keys import CallIdentity, SampleIdentity
from lera_flow.errors import CacheError, StorageError

HEADER = json.dumps({"format": "lera-flow-cassette", "version": CASSETTE_VERSION})


def entry(text: str = "[done()]", *, run: int = 0, **fields: object) -> tuple[str, CachedResponse]:
    identity = CallIdentity(provider="openai", model="openai/x", address={"api_base": "http://127.0.0.1:9/v1"},
                            messages_sha256="m" * 64,
                            sample=SampleIdentity(env="tabletop", task=1, run=run, stage="replan", ordinal=0))
    value = CachedResponse(text=text, provider="openai", model="openai/x", identity=identity, **fields)
    return identity.key(), value


def line(key: str, value: dict | CachedResponse) -> str:
    dumped = value.model_dump(mode="json") if isinstance(value, CachedResponse) else value
    return json.dumps({"key": key, "value": dumped})


def write(path: Path, *lines: str) -> Path:
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_export_import_round_trip_is_sorted_and_stable(tmp_path: Path) -> None:
    source = ResponseCache(tmp_path / "a", "record")
    for run in range(3):
        source.put(*entry(f"t{run}", run=run))
    cassette = tmp_path / "cassette.jsonl"
    assert export_cassette(source, cassette) == 3
    lines = cassette.read_text().splitlines()
    assert json.loads(lines[0]) == {"format": "lera-flow-cassette", "version": 2}
    keys = [json.loads(text)["key"] for text in lines[1:]]
    assert keys == sorted(keys)
    first = json.loads(lines[1])["value"]["identity"]
    assert first["address"] == {"api_base": "http://127.0.0.1:9/v1"} and first["sample"]["task"] == 1
    target = ResponseCache(tmp_path / "b", "replay")
    assert import_cassette(target, cassette) == 3
    assert dict(target.items()) == dict(source.items())
    again = tmp_path / "again.jsonl"
    export_cassette(target, again)
    assert again.read_bytes() == cassette.read_bytes()
    assert import_cassette(target, cassette) == 0  # the same answers again: nothing new, no conflict


def test_a_bad_line_names_file_and_line(tmp_path: Path) -> None:
    cassette = write(tmp_path / "bad.jsonl", HEADER, '{"key": "short", "value": {}}')
    with pytest.raises(CacheError, match=r"bad.jsonl:2"):
        import_cassette(ResponseCache(tmp_path / "c", "record"), cassette)


def test_an_old_cassette_is_refused_naming_its_version(tmp_path: Path) -> None:
    cassette = write(tmp_path / "old.jsonl", json.dumps({"format": "lera-flow-cassette", "version": 1}))
    with pytest.raises(CacheError) as err:
        import_cassette(ResponseCache(tmp_path / "c", "record"), cassette)
    message = str(err.value)
    assert "version 1 is not supported" in message and "reads version 2" in message and "\n" not in message


def test_a_conflicting_answer_is_refused_unless_overwrite(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path / "c", "record")
    key, recorded = entry("[locate('a'), done()]")
    cache.put(key, recorded)
    _, injected = entry("[pick('bomb'), done()]")
    other_key, other = entry("fine", run=5)
    cassette = write(tmp_path / "evil.jsonl", HEADER, line(other_key, other), line(key, injected))
    with pytest.raises(CacheError, match="--overwrite"):
        import_cassette(cache, cassette)
    assert cache.get(key).text == recorded.text and cache.get(other_key) is None  # nothing written
    assert import_cassette(cache, cassette, overwrite=True) == 2
    assert cache.get(key).text == injected.text


@pytest.mark.parametrize("case", ["not hex", "traversal", "newline", "upper", "version 999", "negative tokens",
                                  "negative cost", "same key twice", "duplicate json key", "lone surrogate",
                                  "key does not match identity", "no identity", "no header", "extra field"])
def test_every_bad_entry_is_refused_before_anything_is_written(tmp_path: Path, case: str) -> None:
    good_key, good = entry("good", run=7)
    key, value = entry()
    dumped = value.model_dump(mode="json")
    header, lines = HEADER, [line(good_key, good)]
    if case == "not hex":
        lines.append(line("z" * 64, dumped))
    elif case == "traversal":
        lines.append(line("../.." + "0" * 59, dumped))
    elif case == "newline":
        lines.append(line("0" * 63 + "\n", dumped))
    elif case == "upper":
        lines.append(line(key.upper(), dumped))
    elif case == "version 999":
        header = json.dumps({"format": "lera-flow-cassette", "version": 999})
    elif case == "negative tokens":
        lines.append(line(key, {**dumped, "prompt_tokens": -100000000}))
    elif case == "negative cost":
        lines.append(line(key, {**dumped, "cost_usd": -1e9}))
    elif case == "same key twice":
        lines += [line(key, dumped), line(key, dumped)]
    elif case == "duplicate json key":
        lines.append('{"key": "%s", "value": %s, "key": "%s"}' % (key, json.dumps(dumped), key))
    elif case == "lone surrogate":
        lines.append(line(key, dumped).replace('"[done()]"', '"\\ud800"'))
    elif case == "key does not match identity":
        lines.append(line("0" * 64, dumped))
    elif case == "no identity":
        lines.append(line(key, {k: v for k, v in dumped.items() if k != "identity"}))
    elif case == "no header":
        header = line(key, dumped)
    elif case == "extra field":
        lines.append(json.dumps({"key": key, "value": dumped, "run": "rm -rf"}))
    cassette = write(tmp_path / "bad.jsonl", header, *lines)
    cache = ResponseCache(tmp_path / "c", "record")
    with pytest.raises(CacheError) as err:
        import_cassette(cache, cassette)
    assert "bad.jsonl:" in str(err.value) and "\n" not in str(err.value)
    assert cache.get(good_key) is None


def test_a_huge_line_is_refused_without_reading_it_whole(tmp_path: Path) -> None:
    key, value = entry("x" * (MAX_LINE_BYTES + 10))
    cassette = write(tmp_path / "huge.jsonl", HEADER, line(key, value))
    with pytest.raises(CacheError, match=r"huge.jsonl:2: .*longer than"):
        import_cassette(ResponseCache(tmp_path / "c", "record"), cassette)


@pytest.mark.parametrize("kind", ["symlink", "fifo", "directory"])
def test_export_refuses_anything_but_a_new_path_or_a_regular_file(tmp_path: Path, kind: str) -> None:
    cache = ResponseCache(tmp_path / "c", "record")
    cache.put(*entry())
    precious = tmp_path / "precious.txt"
    precious.write_text("keep me")
    target = tmp_path / "out.jsonl"
    if kind == "symlink":
        target.symlink_to(precious)
    elif kind == "fifo":
        os.mkfifo(target)
    else:
        target.mkdir()
    with pytest.raises(StorageError, match="cannot export to"):
        export_cassette(cache, target)
    assert precious.read_text() == "keep me"
    assert target.is_symlink() if kind == "symlink" else True
    if kind == "fifo":
        import stat

        assert stat.S_ISFIFO(target.lstat().st_mode)


def test_export_onto_a_regular_file_replaces_it(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path / "c", "record")
    cache.put(*entry())
    target = tmp_path / "out.jsonl"
    target.write_text("old")
    assert export_cassette(cache, target) == 1 and target.read_text().startswith(HEADER)
