"""``lera-flow serve`` flags: refused before anything listens, and a light ``--help``."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.cli import main
from tests.commands.test_help_imports import _imported_modules

SERVER_MODULES = ("fastapi", "uvicorn", "starlette", "litellm", "pybullet")


@pytest.mark.parametrize("args", [("--help",), ("serve", "--help"), ("serve-env", "--help")],
                         ids=["help", "serve", "serve-env"])
def test_help_imports_no_server_framework(args: tuple[str, ...]) -> None:
    names = _imported_modules(*args)
    assert sorted(n for n in names if n.split(".")[0] in SERVER_MODULES) == []
    assert "lera_flow.cli" in names


@pytest.mark.parametrize("args, says", [
    (["--host", "0.0.0.0"], "--host 0.0.0.0 listens beyond this machine: give a token"),
    (["--max-in-flight", "0"], "--max-in-flight 0: input should be greater than or equal to 1"),
    (["--request-timeout", "nan"], "--request-timeout nan"),
    (["--body-timeout", "0"], "--body-timeout 0.0: input should be greater than 0"),
    (["--max-request-mb", "nan"], "--max-request-mb nan: give a size between"),
    (["--port", "70000"], "--port 70000"),
    (["--token-file", "/nonexistent/token"], "cannot read the token file /nonexistent/token"),
])
def test_bad_flags_exit_2_naming_the_flag(
    args: list[str], says: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("LERA_FLOW_TOKEN", raising=False)
    assert main(["serve", *args]) == 2
    assert says in capsys.readouterr().err


def test_the_body_timeout_flag_reaches_the_settings() -> None:
    from lera_flow.cli import build_parser
    from lera_flow.commands.serve import settings_from_args
    from lera_flow.service.settings import ServiceSettings

    parse = build_parser().parse_args
    assert settings_from_args(parse(["serve", "--body-timeout", "2.5"]), None).body_timeout_s == 2.5
    assert settings_from_args(parse(["serve"]), None).body_timeout_s == \
        ServiceSettings.model_fields["body_timeout_s"].default


def test_a_short_token_in_the_environment_is_refused(capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LERA_FLOW_TOKEN", "short")
    assert main(["serve"]) == 2
    err = capsys.readouterr().err
    assert "$LERA_FLOW_TOKEN: a token needs at least 16 characters" in err and "short" not in err.split(":", 2)[2]


def test_the_trace_goes_to_the_state_directory_by_default(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from lera_flow.cli import build_parser
    from lera_flow.commands.serve import settings_from_args

    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    expected = tmp_path / "state" / "lera-flow" / "serve.trace.jsonl"
    assert settings_from_args(build_parser().parse_args(["serve"]), None).trace_path == str(expected)
    assert settings_from_args(build_parser().parse_args(["serve", "--trace", "t.jsonl"]), None).trace_path == "t.jsonl"
    assert settings_from_args(build_parser().parse_args(["serve", "--trace", "none"]), None).trace_path is None
    monkeypatch.setenv("XDG_STATE_HOME", "relative/is/ignored")  # as the XDG spec says
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert settings_from_args(build_parser().parse_args(["serve"]), None).trace_path == str(
        tmp_path / "home" / ".local" / "state" / "lera-flow" / "serve.trace.jsonl")


def test_a_served_request_is_traced_in_the_state_directory_and_the_start_line_says_where(tmp_path: Path) -> None:
    import httpx

    from tests.servers import ServerProcess

    checkout, state = tmp_path / "checkout", tmp_path / "state"
    checkout.mkdir()
    server = ServerProcess("serve", "--model", "reference", "--cache-mode", "off", cwd=checkout,
                           env={"XDG_STATE_HOME": str(state), "LERA_FLOW_TOKEN": ""}).start()
    try:
        assert httpx.get(server.url + "/v1/pipelines", timeout=30).status_code == 200
    finally:
        assert server.stop() == 0, server.stderr
    trace = state / "lera-flow" / "serve.trace.jsonl"
    assert f"traces: {trace}" in server.banner
    assert trace.read_text().count("\n") >= 1
    assert list(checkout.iterdir()) == []  # nothing left in the working directory
