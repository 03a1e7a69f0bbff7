"""Router settings from CLI arguments; the key never shows."""

from __future__ import annotations

from lera_flow.cli import build_parser
from lera_flow.router import RouterSettings, build_router
from lera_flow.router.settings import redact_url


def test_from_args_reads_the_common_model_options(tmp_path) -> None:  # type: ignore[no-untyped-def]
    args = build_parser().parse_args(
        ["replan", "--model", "openai/gpt-4o", "--instruction", "x", "--plan", "done()",
         "--api-base", "http://127.0.0.1:9/v1", "--timeout", "7", "--retries", "1",
         "--max-concurrency", "2", "--budget", "0.5", "--cache-mode", "replay", "--cache-dir", str(tmp_path)]
    )
    settings = RouterSettings.from_args(args)
    assert (settings.api_base, settings.timeout_s, settings.retries) == ("http://127.0.0.1:9/v1", 7.0, 1)
    assert (settings.max_concurrency, settings.budget_usd, settings.cache_mode) == (2, 0.5, "replay")
    router = build_router(args)
    assert router.cache is not None and router.cache.mode == "replay"
    assert router.limiter.max_concurrency == 2


def test_the_model_is_each_requests_never_the_routers() -> None:
    args = build_parser().parse_args(["run", "--model", "reference", "openai/x"])
    assert "model" not in RouterSettings.model_fields
    assert build_router(args, model="openai/x").settings == RouterSettings.from_args(args)
    assert RouterSettings.model_validate({"model": "openai/gpt-4o", "retries": 1}).retries == 1  # older run.json


def test_off_mode_opens_no_cache() -> None:
    assert build_router(RouterSettings(cache_mode="off")).cache is None


def test_api_key_is_secret() -> None:
    settings = RouterSettings(api_key="sk-hidden-123")  # type: ignore[arg-type]
    assert "sk-hidden-123" not in repr(settings) and "sk-hidden-123" not in settings.model_dump_json()
    copy = build_router(settings, retries=0).settings
    assert copy.api_key is not None and copy.api_key.get_secret_value() == "sk-hidden-123"


def test_redact_url() -> None:
    assert redact_url("https://u:p@host:8080/v1?key=s#x") == "https://host:8080/v1"
    assert redact_url(None) is None
