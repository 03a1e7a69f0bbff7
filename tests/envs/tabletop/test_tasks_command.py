"""``lera-flow tasks``: dispatches to the environment package's ``describe_tasks``."""

from __future__ import annotations

import pytest

from lera_flow.cli import main
from lera_flow.commands.tasks import describe
from lera_flow.envs.tabletop import TASKS
from lera_flow.errors import UsageError


def test_lists_the_tabletop_tasks(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tasks", "--env", "tabletop"]) == 0
    out = capsys.readouterr().out
    for task in TASKS:
        assert task.instruction in out


def test_unknown_environment_is_a_usage_error_with_a_suggestion() -> None:
    with pytest.raises(UsageError, match="did you mean 'tabletop'"):
        describe("tabletp")
    assert main(["tasks", "--env", "tabletp"]) == 2
