"""A distinctive API key must never reach the cache, a cassette, an error or a log."""

from __future__ import annotations

import logging
from pathlib import Path

import pytest

from lera_flow.cache import ResponseCache, export_cassette
from lera_flow.errors import ProviderError
from lera_flow.pipeline.examples import example_inputs
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.pipeline.runner import run_pipeline
from lera_flow.router import Router, RouterSettings
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.pipeline.test_runner import vlm_reply

SECRET = "sk-LERA-SECRET-7f3a9c2e51d84b06"
BASIC_PASSWORD = "pw-LERA-BASIC-0c9d8e7f"


def files_containing(root: Path, needle: bytes) -> list[Path]:
    return [p for p in root.rglob("*") if p.is_file() and needle in p.read_bytes()]


@pytest.mark.parametrize("via", ["env", "settings"])
def test_api_key_is_nowhere_on_disk_or_in_logs(
    via: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture,
    capfd: pytest.CaptureFixture[str],
) -> None:
    caplog.set_level(logging.DEBUG)
    cache_dir, cassette = tmp_path / "cache", tmp_path / "cassettes" / "run.jsonl"
    pipeline = load_pipeline("lera", default_model="openai/fake-vlm")
    if via == "env":
        monkeypatch.setenv("OPENAI_API_KEY", SECRET)
    key = None if via == "env" else SECRET
    with FakeOpenAIServer(vlm_reply) as server:
        server.enqueue(FakeReply.rate_limited(0.05), FakeReply.server_error(500))  # errors get logged too
        settings = RouterSettings(
            api_base=server.url, api_key=key, retries=3,  # type: ignore[arg-type]
            api_key_env="OPENAI_API_KEY" if via == "env" else None,  # named: it may go to this host
            backoff_initial_s=0.01, backoff_max_s=0.02,
        )
        recorded = run_pipeline(pipeline, example_inputs(), Router(settings, ResponseCache(cache_dir, "record")))
        assert recorded.ok
        # The key really was used: the server saw it, so absence elsewhere means something.
        assert any(r.headers.get("authorization") == f"Bearer {SECRET}" for r in server.chat_requests)
        server.set_default(FakeReply.unauthorized())
        failed = run_pipeline(pipeline, example_inputs().model_copy(update={"instruction": "other"}),
                              Router(settings, ResponseCache(cache_dir, "record")))
        assert failed.failure is not None and SECRET not in failed.failure.message
    replayed = run_pipeline(pipeline, example_inputs(), Router(settings, ResponseCache(cache_dir, "replay")))
    assert replayed.plan == recorded.plan
    export_cassette(ResponseCache(cache_dir, "replay"), cassette)
    assert cassette.stat().st_size > 0 and list(cache_dir.iterdir())
    assert files_containing(tmp_path, SECRET.encode()) == []
    assert SECRET not in caplog.text and "retrying" in caplog.text
    out, err = capfd.readouterr()
    assert SECRET not in out and SECRET not in err
    assert SECRET not in repr(settings) and SECRET not in settings.model_dump_json()
    assert SECRET not in recorded.model_dump_json() and SECRET not in failed.model_dump_json()


def test_api_base_credentials_stay_out_of_errors(tmp_path: Path) -> None:
    server = FakeOpenAIServer(FakeReply.server_error(500)).start()
    try:
        base = server.url.replace("http://", f"http://user:{BASIC_PASSWORD}@") + f"?token={BASIC_PASSWORD}"
        router = Router(RouterSettings(api_base=base, api_key=SECRET, retries=0), ResponseCache(tmp_path, "record"))
        from tests.router.builders import request

        with pytest.raises(ProviderError) as err:
            router.complete(request())
    finally:
        server.stop()
    assert BASIC_PASSWORD not in str(err.value) and SECRET not in str(err.value)
    assert files_containing(tmp_path, BASIC_PASSWORD.encode()) == []
