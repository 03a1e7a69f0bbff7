"""Replaying the committed cassettes offline reproduces the committed episode records and summaries.

Each recording is imported into a fresh cache and run again with
``lera-flow run --cache-mode replay`` in this process, with every socket
connection refused: a replay that tried to reach any server (even the loopback
fake) fails. Wall-clock fields are the only thing not compared.
"""

from __future__ import annotations

import socket
from pathlib import Path
from typing import Any

import pytest

from lera_flow.cache.cassettes import import_cassette
from lera_flow.cache.response_store import ResponseCache
from lera_flow.cli import main as lera_flow
from tests.regression import expected
from tests.regression.recordings import FAKE_API_KEY, RECORDINGS, Recording, recorded_api_base

pytestmark = pytest.mark.regression

RERECORD = "python -m tests.regression.record"


@pytest.fixture
def connection_attempts(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """Refuse every outgoing connection, loopback included, and list the attempts."""
    attempts: list[Any] = []

    def refuse(address: Any) -> Any:
        attempts.append(address)
        raise ConnectionRefusedError(f"a replay must not connect anywhere (tried {address!r})")

    monkeypatch.setattr(socket, "create_connection", lambda address, *a, **k: refuse(address))
    monkeypatch.setattr(socket.socket, "connect", lambda self, address: refuse(address))
    monkeypatch.setattr(socket.socket, "connect_ex", lambda self, address: refuse(address))
    return attempts


@pytest.fixture
def provider_calls(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Make any real provider call fail loudly, and list them."""
    from lera_flow.router.litellm_provider import LiteLLMProvider

    calls: list[str] = []

    def complete(self: Any, request: Any, *, provider: str) -> Any:
        calls.append(f"{provider}:{request.stage}")
        raise AssertionError(f"replay called the {provider} provider for stage {request.stage!r}")

    monkeypatch.setattr(LiteLLMProvider, "complete", complete)
    return calls


def replay(rec: Recording, tmp_path: Path) -> tuple[Path, int]:
    """Import ``rec``'s cassette into a fresh cache and replay its run; returns (run dir, entries)."""
    cache_dir = tmp_path / "cache"
    with ResponseCache(cache_dir, "record") as cache:
        entries = import_cassette(cache, rec.cassette)
    out = tmp_path / "run"
    code = lera_flow(rec.run_args(mode="replay", cache_dir=cache_dir, out=out,
                                  api_base=recorded_api_base(rec.cassette)))
    assert code == 0, (
        f"lera-flow run --cache-mode replay exited with {code} (a CacheMiss above means a prompt changed; "
        f"if the change is intended, re-record: {RERECORD} {rec.name})"
    )
    return out, entries


@pytest.mark.parametrize("rec", RECORDINGS, ids=lambda r: r.name)
def test_replay_reproduces_the_recorded_run(
    rec: Recording,
    tmp_path: Path,
    connection_attempts: list[Any],
    provider_calls: list[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", FAKE_API_KEY)  # set, as when recording, but never needed
    run_dir, entries = replay(rec, tmp_path)
    assert connection_attempts == [] and provider_calls == []

    actual = expected.run_episodes(run_dir)
    wanted = expected.load_episodes(rec.expected_episodes)
    assert [expected.episode_key(e) for e in actual] == [expected.episode_key(e) for e in wanted]
    for want, got in zip(wanted, actual):
        difference = expected.first_difference(want, got)
        assert difference is None, (
            f"episode {expected.episode_key(want)} changed at {difference}; "
            f"if intended, re-record with `{RERECORD} {rec.name}` and review the diff"
        )
    difference = expected.first_difference(
        expected.load_summary(rec.expected_summary), expected.run_summary(run_dir))
    assert difference is None, f"summary changed at {difference}"

    stages = [s for e in actual for r in e["replans"] for s in r["result"]["stages"]]
    assert stages and all(s["cache_hit"] for s in stages)
    used = sum(s["attempts"] for s in stages)
    assert entries > 0
    with ResponseCache(tmp_path / "cache", "replay") as cache:
        stats = cache.stats()
    assert (stats.hits, stats.misses) == (used, 0)
    assert FAKE_API_KEY not in "".join(p.read_text(errors="replace") for p in run_dir.rglob("*.json*"))
