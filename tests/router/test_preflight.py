"""Checks before the first episode: bad model strings, URLs, credentials and search paths stop
the run with exit 2, before anything is written or called."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.cli import main
from lera_flow.errors import AuthenticationError, UsageError
from lera_flow.router.preflight import check_api_base, check_credentials, check_model_string, check_run
from lera_flow.router.settings import RouterSettings


@pytest.mark.parametrize("model", ["", " openai/gpt-4o", "openai/gpt 4o", "openai/", "/gpt-4o", "nonsense/x"])
def test_bad_model_strings(model: str) -> None:
    with pytest.raises(UsageError, match="--model"):
        check_model_string(model)


@pytest.mark.parametrize("model", ["reference", "scripted/x", "openai/gpt-4o", "gemini/gemini-1.5-pro", "ollama/llava"])
def test_good_model_strings(model: str) -> None:
    check_model_string(model)


@pytest.mark.parametrize("url", ["localhost:8000", "ftp://x/v1", "http://", "not a url"])
def test_api_base_must_be_an_http_url(url: str) -> None:
    with pytest.raises(UsageError, match="--api-base"):
        check_api_base(url)


def test_a_missing_key_is_an_authentication_error_with_exit_2(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(AuthenticationError, match="OPENAI_API_KEY") as info:
        check_credentials("openai/gpt-4o-mini", RouterSettings())
    assert info.value.exit_code == 2
    monkeypatch.setenv("OPENAI_API_KEY", "sk-present-but-fake")
    check_credentials("openai/gpt-4o-mini", RouterSettings())
    monkeypatch.delenv("OPENAI_API_KEY")
    check_credentials("openai/local-model", RouterSettings(api_base="http://127.0.0.1:9/v1"))  # local server


def test_a_search_path_entry_must_exist(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="does not exist"):
        check_run(["reference"], RouterSettings(), [str(tmp_path / "missing")])
    (tmp_path / "file").write_text("x")
    with pytest.raises(UsageError, match="is not a folder"):
        check_run(["reference"], RouterSettings(), [str(tmp_path / "file")])


def test_run_stops_before_the_first_episode(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    out = tmp_path / "run"
    code = main(["run", "--pipeline", "lera", "--model", "openai/gpt-4o-mini", "--tasks", "1", "--runs", "1",
                 "--out", str(out), "--no-progress", "--cache-dir", str(tmp_path / "cache")])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing OPENAI_API_KEY" in err[0]
    assert not out.exists() and not (tmp_path / "cache").exists()


def test_a_budget_needs_every_price_or_a_call_cap() -> None:
    from lera_flow.router.preflight import check_prices

    models = ["openai/gpt-4o", "azure/my-deployment"]
    assert check_prices(models, RouterSettings(cache_mode="off")) == ["azure/my-deployment"]
    with pytest.raises(UsageError, match="--price azure/my-deployment=IN,OUT"):
        check_prices(models, RouterSettings(cache_mode="off", budget_usd=5))
    assert check_prices(models, RouterSettings(cache_mode="off", budget_usd=5, max_calls=100)) == ["azure/my-deployment"]
    priced = RouterSettings(cache_mode="off", budget_usd=5, prices={"azure/my-deployment": (2.5, 10)})
    assert check_prices(models, priced) == []
