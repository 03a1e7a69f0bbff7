"""``lera-flow tasks [--env NAME]``: print an environment's task suite.

Dispatches by environment name: the environment package named in
``lera_flow.envs.ENVIRONMENTS`` provides ``describe_tasks() -> str`` (for
example ``lera_flow.envs.tabletop.describe_tasks``), so a new environment
plugs in without editing this file.
"""

from __future__ import annotations

import argparse
import difflib
import importlib

from lera_flow.envs import ENVIRONMENTS
from lera_flow.errors import UsageError


def describe(env: str) -> str:
    """The task listing of environment ``env``."""
    if env not in ENVIRONMENTS:
        close = difflib.get_close_matches(env, ENVIRONMENTS, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise UsageError(f"unknown environment {env!r} (known: {', '.join(ENVIRONMENTS)}){hint}")
    module_name = ENVIRONMENTS[env].partition(":")[0]
    module = importlib.import_module(module_name)
    describe_tasks = getattr(module, "describe_tasks", None)
    if describe_tasks is None:
        raise UsageError(f"environment {env!r} ({module_name}) does not provide describe_tasks()")
    return str(describe_tasks())


def main(args: argparse.Namespace) -> int:
    print(describe(args.env))
    return 0
