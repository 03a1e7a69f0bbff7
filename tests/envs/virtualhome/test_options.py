"""``--env-opt`` for VirtualHome: a suite or a task file, and which environment each builds."""

from __future__ import annotations

import pytest

from lera_flow.envs.virtualhome import ENTRY, VirtualHomeEnv, build_env
from lera_flow.envs.virtualhome.env_graph_tasks import GraphTasksEnv
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.errors import UsageError


def test_the_default_is_the_chaos_suite() -> None:
    options = VirtualHomeOptions()
    assert options.tasks_from == "chaos"
    assert isinstance(build_env(options), VirtualHomeEnv)


def test_suite_eai_and_a_task_file_build_graph_environments(tmp_path) -> None:  # type: ignore[no-untyped-def]
    assert VirtualHomeOptions(suite="eai").tasks_from == "eai"
    assert isinstance(build_env(VirtualHomeOptions(suite="eai")), GraphTasksEnv)
    assert VirtualHomeOptions(dataset="x.yaml").tasks_from == "file"


@pytest.mark.parametrize(
    "values,fragment",
    [
        ({"suite": "eia"}, "suite"),
        ({"suite": "eai", "dataset": "mine.yaml"}, "either suite"),
        ({"suit": "eai"}, "did you mean 'suite'?"),
    ],
)
def test_bad_values_are_one_line_usage_errors(values: dict, fragment: str) -> None:
    with pytest.raises(UsageError, match=fragment):
        ENTRY.parse_options(values)


def test_the_chaos_class_refuses_other_suites() -> None:
    with pytest.raises(UsageError, match="build_env"):
        VirtualHomeEnv(suite="eai")
