"""No API key in anything lera-flow writes or prints, however the key was given."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.cli import main
from lera_flow.errors import AuthenticationError
from lera_flow.redaction import environment_secrets, redact
from tests.fakeserver import FakeOpenAIServer, FakeReply

ENV_KEY = "sk-proj-LEAKCHECK-4c1f9b7e2a6d"


@pytest.mark.parametrize(
    ("text", "leaked", "kept"),
    [
        ("Incorrect API key provided: Bearer sk-abc123def456. You can find", "sk-abc123def456",
         "Incorrect API key provided: Bearer *** You can find"),
        ("Authorization: Bearer eyJhbGciOi.payload.sig", "eyJhbGciOi", "Authorization: Bearer ***"),
        ("GET https://x.example/v1?key=AIzaSyA1234567890abcdefghijk", "AIzaSyA1234567890abcdefghijk",
         "GET https://x.example/v1?key=***"),
        ("bad token: api_key='abcdef123456'", "abcdef123456", "bad token: api_key='***'"),
        ("x-api-key: 0123456789abcdef", "0123456789abcdef", "x-api-key: ***"),
        ("http://user:hunter22@127.0.0.1:8000/v1", "hunter22", "http://127.0.0.1:8000/v1"),
    ],
)
def test_credential_shaped_tokens_are_masked(text: str, leaked: str, kept: str) -> None:
    out = redact(text)
    assert leaked not in out
    assert out == kept  # the rest of the message stays readable


def test_ordinary_text_is_left_alone() -> None:
    text = "pick('cyan block') failed: the key fact is that blocks may drop"
    assert redact(text) == text


def test_values_of_secret_environment_variables_are_masked(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GROQ_API_KEY", "gsk_plainvalue_without_prefix_42")
    monkeypatch.setenv("LERA_FLOW_TOKEN", "service-token-value")
    monkeypatch.setenv("SHORT_KEY", "1")  # too short to mask words
    assert "gsk_plainvalue_without_prefix_42" in environment_secrets()
    out = redact("echo gsk_plainvalue_without_prefix_42 and service-token-value, 1 item")
    assert "gsk_plainvalue" not in out and "service-token-value" not in out and "1 item" in out


def test_provider_errors_are_redacted_when_made(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", ENV_KEY)
    error = AuthenticationError(f"Incorrect API key provided: {ENV_KEY}", provider="openai", model="openai/x")
    assert ENV_KEY not in str(error)


def test_a_failing_run_writes_the_env_key_nowhere(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]
) -> None:
    """The key in OPENAI_API_KEY, sent to this server because --api-key-env names it (a
    provider's own key never goes to another host unasked); the server echoes it back."""
    monkeypatch.setenv("OPENAI_API_KEY", ENV_KEY)
    monkeypatch.chdir(tmp_path)
    with FakeOpenAIServer(FakeReply.unauthorized_echoing_key()) as server:
        code = main([
            "run", "--env", "tabletop", "--pipeline", "lera", "--model", "openai/gpt-4o-mini",
            "--api-base", server.url, "--api-key-env", "OPENAI_API_KEY",  # named: it may go to this host
            "--tasks", "1", "--runs", "2", "--retries", "0",
            "--env-opt", "drop_probability=1", "--cache-mode", "record", "--cache-dir", "cache",
            "--out", "run", "--no-progress",
        ])
        seen = [r.headers.get("authorization") for r in server.chat_requests]
    assert f"Bearer {ENV_KEY}" in seen  # the key really went out, and came back in the error
    assert code == 1
    out, err = capfd.readouterr()
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert any(p.name == "episodes.jsonl" for p in written) and any(p.name == "report.html" for p in written)
    assert "Incorrect API key provided" in (tmp_path / "run" / "episodes.jsonl").read_text()
    leaks = [str(p) for p in written if ENV_KEY.encode() in p.read_bytes()]
    assert leaks == []
    assert ENV_KEY not in out and ENV_KEY not in err
