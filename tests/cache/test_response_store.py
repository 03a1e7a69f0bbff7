"""The diskcache-backed response store: values, counters, concurrent writers."""

from __future__ import annotations

import multiprocessing
from pathlib import Path

import pytest

from lera_flow.cache import CachedResponse, ResponseCache
from lera_flow.errors import UsageError


def value(text: str = "hello", **kw: object) -> CachedResponse:
    return CachedResponse(
        text=text, provider="openai", model="openai/x", created_at=CachedResponse.now(), **kw  # type: ignore[arg-type]
    )


def test_put_get_round_trip_and_counters(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path / "c", "record")
    assert cache.get("a" * 64) is None
    cache.put("a" * 64, value(prompt_tokens=3, cost_usd=None))
    got = cache.get("a" * 64)
    assert got is not None and got.text == "hello" and got.prompt_tokens == 3 and got.cost_usd is None
    stats = cache.stats()
    assert (stats.entries, stats.hits, stats.misses) == (1, 1, 1)
    cache.close()
    reopened = ResponseCache(tmp_path / "c", "replay")
    assert reopened.stats().hits == 1  # counters persist for `lera-flow cache stats`
    assert reopened.clear() == 1 and reopened.stats().entries == 0 and reopened.stats().hits == 0


def test_values_are_json_with_a_version(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path, "record")
    cache.put("b" * 64, value())
    raw = cache._open().get("b" * 64)
    assert isinstance(raw, str) and '"version":2' in raw


def test_unknown_mode_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="cache mode"):
        ResponseCache(tmp_path, "sometimes")  # type: ignore[arg-type]


def _writer(directory: str, worker: int) -> None:
    cache = ResponseCache(directory, "record")
    for i in range(40):
        cache.put(f"{worker:02d}{i:062d}", value(f"w{worker} #{i}"))
    cache.close()


def test_concurrent_processes_write_safely(tmp_path: Path) -> None:
    ctx = multiprocessing.get_context("fork")
    procs = [ctx.Process(target=_writer, args=(str(tmp_path), w)) for w in range(3)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
        assert p.exitcode == 0
    cache = ResponseCache(tmp_path, "replay")
    entries = dict(cache.items())
    assert len(entries) == 120
    assert entries[f"{1:02d}{7:062d}"].text == "w1 #7"


def test_cache_pickles_for_process_pools(tmp_path: Path) -> None:
    import pickle

    cache = ResponseCache(tmp_path, "record")
    cache.put("c" * 64, value("x"))
    clone = pickle.loads(pickle.dumps(cache))
    assert clone.mode == "record" and clone.get("c" * 64).text == "x"  # type: ignore[union-attr]
