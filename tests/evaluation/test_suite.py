"""--tasks parsing and the canonical scenario order."""

from __future__ import annotations

import pytest

from lera_flow.errors import UsageError
from lera_flow.evaluation.suite import parse_tasks, scenario_keys, sort_key


def test_parse_tasks() -> None:
    assert parse_tasks("all", [3, 1, 2]) == [1, 2, 3]
    assert parse_tasks("3,1", range(1, 11)) == [1, 3]
    assert parse_tasks("2-4,9", range(1, 11)) == [2, 3, 4, 9]
    with pytest.raises(UsageError, match="no task 11"):
        parse_tasks("11", range(1, 11))
    with pytest.raises(UsageError, match="not a task id"):
        parse_tasks("one", range(1, 11))


def test_scenarios_cross_product_and_oracle_once() -> None:
    keys = scenario_keys(["none", "lera"], ["reference", "openai/x"], [1, 2], 3)
    assert len(keys) == 2 * 3 + 2 * 2 * 3
    assert {k[1] for k in keys if k[0] == "none"} == {"reference"}
    assert sorted(keys, key=lambda k: sort_key(k, ["none", "lera"], ["reference", "openai/x"])) == keys
