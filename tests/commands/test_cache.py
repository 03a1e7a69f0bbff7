"""``lera-flow cache stats|clear|export|import``."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.cache import CachedResponse, ResponseCache
from lera_flow.cache.keys import CallIdentity
from lera_flow.cli import main

IDENTITY = CallIdentity(provider="openai", model="openai/x", messages_sha256="m" * 64)
KEY = IDENTITY.key()


def test_stats_export_import_clear(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = tmp_path / "a"
    with ResponseCache(source, "record") as cache:
        cache.put(KEY, CachedResponse(text="x", provider="openai", model="openai/x", identity=IDENTITY))
        cache.get(KEY)
        cache.get("2" * 64)
    assert main(["cache", "stats", "--cache-dir", str(source)]) == 0
    out = capsys.readouterr().out
    assert "entries:   1" in out and "hits:      1" in out and "misses:    1 (50.0% hits)" in out
    cassette = tmp_path / "run.jsonl"
    assert main(["cache", "export", "--cache-dir", str(source), str(cassette)]) == 0
    assert main(["cache", "import", "--cache-dir", str(tmp_path / "b"), str(cassette)]) == 0
    assert "imported 1 new entries" in capsys.readouterr().out
    assert ResponseCache(tmp_path / "b", "replay").get(KEY) is not None
    assert main(["cache", "clear", "--cache-dir", str(source)]) == 0
    assert ResponseCache(source, "replay").stats().entries == 0
    assert main(["cache", "import", "--cache-dir", str(source), str(tmp_path / "missing.jsonl")]) == 2
