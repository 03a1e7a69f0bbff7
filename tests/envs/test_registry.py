"""The environment registry: entries by entry point, options validated before any simulator loads."""

from __future__ import annotations

import subprocess
import sys
from importlib.metadata import entry_points

import pytest

from lera_flow.envs import ENTRY_POINT_GROUP, environment_names, get_entry, make_env, runs_per_task
from lera_flow.errors import UsageError


def test_the_built_in_environments_are_registered_as_entry_points() -> None:
    names = {point.name for point in entry_points(group=ENTRY_POINT_GROUP)}
    assert {"tabletop", "virtualhome"} <= names
    assert {"tabletop", "virtualhome"} <= set(environment_names())


def test_an_entry_is_read_without_importing_the_simulator() -> None:
    probe = (
        "import sys; from lera_flow.envs import get_entry; "
        "[get_entry(n).options() for n in ('tabletop', 'virtualhome')]; "
        "heavy = [m for m in ('pybullet', 'evolving_graph', 'litellm') if m in sys.modules]; "
        "print(heavy)"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
    entry = get_entry("tabletop")
    assert entry.action_schema == "tabletop" and entry.runs_per_task == 10
    assert "drop_probability" in entry.options.model_fields
    assert runs_per_task("virtualhome") == 1


def test_unknown_environment_suggests_the_closest() -> None:
    with pytest.raises(UsageError, match=r"unknown environment 'tabeltop' \(environments: .*tabletop.*\); "
                                         r"did you mean 'tabletop'\?$"):
        get_entry("tabeltop")


def test_make_env_validates_options_before_building() -> None:
    with pytest.raises(UsageError, match="drop_probability"):
        make_env("tabletop", {"drop_probability": 3})
    with pytest.raises(UsageError, match="no option 'bogus'"):
        make_env("tabletop", bogus=1)
