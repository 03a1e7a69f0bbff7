"""How many environments a worker's ``Runtime`` may hold: one per episode at once, within its allowance."""

from __future__ import annotations

from lera_flow.envs import get_entry
from lera_flow.evaluation.runtime import SIMULATOR_ALLOWANCE_MB, simulators


def test_one_environment_per_episode_at_once_within_the_allowance() -> None:
    assert simulators(10.0, 4) == 4
    assert simulators(10.0, 1) == 1
    cap = 1 + int(SIMULATOR_ALLOWANCE_MB // 100.0)
    assert simulators(100.0, 64) == cap < 64


def test_an_environment_of_unknown_size_is_shared() -> None:
    assert simulators(None, 32) == 1


def test_tabletop_declares_its_size() -> None:
    assert get_entry("tabletop").simulator_mb
