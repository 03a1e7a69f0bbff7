"""The service token: where it comes from, when it is required, and how it is compared."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.errors import ServiceAuthError, UsageError
from lera_flow.http_common import auth
from lera_flow.http_common.auth import BearerCheck, check_exposure, is_loopback, load_token

TOKEN = "a-token-of-enough-length-42"


def test_the_token_file_wins_over_the_environment(tmp_path: Path) -> None:
    path = tmp_path / "token"
    path.write_text(f"  {TOKEN}\n")
    assert load_token(str(path), {"LERA_FLOW_TOKEN": "another-token-from-the-env"}) == TOKEN
    assert load_token(None, {"LERA_FLOW_TOKEN": TOKEN}) == TOKEN
    assert load_token(None, {}) is None


def test_a_short_or_unreadable_token_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="at least 16 characters.*secrets.token_urlsafe"):
        load_token(None, {"LERA_FLOW_TOKEN": "short"})
    with pytest.raises(UsageError, match="cannot read the token file .*missing .*check --token-file"):
        load_token(str(tmp_path / "missing"), {})


@pytest.mark.parametrize("text", ["PATH=/usr/bin\0HOME=/root\0LERA_FLOW_TOKEN=x", "token-with-a-bell-\a-in-it",
                                  "token-with-an-escape-\x1b[31m", "token-with-a-delete-\x7f-in-it"])
def test_a_token_with_control_characters_is_refused(tmp_path: Path, text: str) -> None:
    path = tmp_path / "token"
    path.write_text(text)
    with pytest.raises(UsageError, match="no spaces or control characters"):
        load_token(str(path), {})
    with pytest.raises(UsageError, match="no spaces or control characters"):
        load_token(None, {"LERA_FLOW_TOKEN": text})


def test_proc_self_environ_is_no_token() -> None:
    environ = Path("/proc/self/environ")
    if not environ.exists() or len(environ.read_bytes().strip()) < 16:
        pytest.skip("no /proc/self/environ to read here")
    with pytest.raises(UsageError, match="control characters"):
        load_token(str(environ), {})


@pytest.mark.parametrize("host, loopback", [
    ("127.0.0.1", True), ("127.0.0.2", True), ("localhost", True), ("::1", True), ("[::1]", True),
    ("0.0.0.0", False), ("::", False), ("192.168.1.20", False), ("robot.local", False),
])
def test_only_loopback_addresses_count_as_loopback(host: str, loopback: bool) -> None:
    assert is_loopback(host) is loopback


def test_listening_beyond_loopback_needs_a_token() -> None:
    with pytest.raises(UsageError, match="--host 0.0.0.0 listens beyond this machine"):
        check_exposure("0.0.0.0", None, "serve")
    check_exposure("0.0.0.0", TOKEN, "serve")
    check_exposure("127.0.0.1", None, "serve")


def test_the_bearer_token_is_compared_in_constant_time(monkeypatch: pytest.MonkeyPatch) -> None:
    compared: list[tuple[bytes, bytes]] = []
    real = auth.hmac.compare_digest

    def spy(a: bytes, b: bytes) -> bool:
        compared.append((a, b))
        return real(a, b)

    monkeypatch.setattr(auth.hmac, "compare_digest", spy)
    check = BearerCheck(TOKEN)
    check.check(f"Bearer {TOKEN}")
    with pytest.raises(ServiceAuthError, match="wrong"):
        check.check("Bearer nope")
    assert compared == [(TOKEN.encode(), TOKEN.encode()), (b"nope", TOKEN.encode())]
    for header in (None, "", TOKEN, f"Basic {TOKEN}"):
        with pytest.raises(ServiceAuthError, match="needs 'Authorization: Bearer"):
            check.check(header)
    BearerCheck(None).check(None)  # no token configured: loopback use, anything goes
