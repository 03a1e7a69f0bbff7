"""``lera-flow serve-env`` flags: refused before any environment is built."""

from __future__ import annotations

import pytest

from lera_flow.cli import main


@pytest.mark.parametrize("args, says", [
    (["remote"], "serve-env remote would serve a client of itself"),
    (["tabeltop"], "unknown environment 'tabeltop'"),
    (["tabletop", "--host", "0.0.0.0"], "serve-env --host 0.0.0.0 listens beyond this machine"),
    (["tabletop", "--env-opt", "drop_probabilty=1"], "did you mean 'drop_probability'"),
    (["tabletop", "--max-sessions", "0"], "--max-sessions must be at least 1"),
])
def test_bad_arguments_exit_2(args: list[str], says: str, capsys: pytest.CaptureFixture[str],
                              monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("LERA_FLOW_TOKEN", raising=False)
    assert main(["serve-env", *args]) == 2
    assert says in capsys.readouterr().err
