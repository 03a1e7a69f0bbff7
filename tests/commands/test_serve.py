"""``lera-flow serve`` flags: refused before anything listens, and a light ``--help``."""

from __future__ import annotations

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


def test_a_short_token_in_the_environment_is_refused(capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LERA_FLOW_TOKEN", "short")
    assert main(["serve"]) == 2
    err = capsys.readouterr().err
    assert "$LERA_FLOW_TOKEN: a token needs at least 16 characters" in err and "short" not in err.split(":", 2)[2]
