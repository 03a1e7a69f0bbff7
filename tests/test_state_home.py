"""The state directory: ``$XDG_STATE_HOME/lera-flow``, else ``~/.local/state/lera-flow``."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.state_home import serve_trace_path, state_dir


@pytest.mark.parametrize("xdg, expected", [
    ("/srv/state", Path("/srv/state/lera-flow")),
    ("", Path("/home/robot/.local/state/lera-flow")),
    ("not/absolute", Path("/home/robot/.local/state/lera-flow")),  # the XDG spec ignores a relative path
])
def test_state_dir_follows_xdg(monkeypatch: pytest.MonkeyPatch, xdg: str, expected: Path) -> None:
    monkeypatch.setenv("HOME", "/home/robot")
    monkeypatch.setenv("XDG_STATE_HOME", xdg)
    assert state_dir() == expected
    assert serve_trace_path() == str(expected / "serve.trace.jsonl")
