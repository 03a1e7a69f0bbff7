"""Every command has an example and every flag says what it does and its default."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from lera_flow.cli import build_parser


def subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("name", sorted(subcommands()))
def test_every_flag_has_help_and_every_command_an_example(name: str) -> None:
    command = subcommands()[name]
    assert command.epilog and command.epilog.startswith("examples:"), name
    assert f"lera-flow {name}" in command.epilog
    for action in command._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        assert action.help, f"lera-flow {name}: {action.option_strings or action.dest} has no help"
    text = command.format_help()
    for action in command._actions:
        if action.option_strings and action.default not in (None, False, [], argparse.SUPPRESS):
            default = " ".join(map(str, action.default)) if isinstance(action.default, list) else str(action.default)
            assert f"default: {default}" in " ".join(text.split()), (name, action.dest)


def test_tasks_piped_into_head_does_not_raise() -> None:
    done = subprocess.run(f"{sys.executable} -m lera_flow tasks | head -1", shell=True, capture_output=True,
                          text=True, timeout=60)
    assert done.stdout.startswith("tabletop:")
    assert "BrokenPipeError" not in done.stderr and "Traceback" not in done.stderr


def test_no_pybullet_banner_on_stderr(tmp_path) -> None:
    done = subprocess.run([sys.executable, "-m", "lera_flow", "tasks", "--json"], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path)
    assert done.returncode == 0 and "pybullet build time" not in done.stderr + done.stdout
