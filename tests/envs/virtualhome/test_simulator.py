"""Lazy simulator import: a missing ``eai-eval`` is a SimulationError naming the install step."""

from __future__ import annotations

import subprocess
import sys

import pytest

from lera_flow.envs.virtualhome import simulator as sim_module
from lera_flow.errors import SimulationError


def test_missing_package_names_the_install_command(monkeypatch) -> None:
    sim_module.simulator.cache_clear()
    monkeypatch.setitem(sys.modules, "virtualhome_eval.simulation.evolving_graph", None)
    try:
        with pytest.raises(SimulationError) as info:
            sim_module.simulator()
        assert sim_module.INSTALL_COMMAND in str(info.value)
        assert 'pip install --no-deps "eai-eval==1.0.5"' in str(info.value)
    finally:
        sim_module.simulator.cache_clear()


def test_importing_the_package_does_not_import_the_simulator() -> None:
    code = (
        "import sys, lera_flow.envs.virtualhome as vh; vh.describe_tasks(); "
        "print(any(m.startswith('virtualhome_eval') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_listing_the_eai_suite_does_not_import_the_simulator() -> None:
    code = (
        "import sys, lera_flow.envs.virtualhome as vh; "
        "from lera_flow.envs.virtualhome.options import VirtualHomeOptions; "
        "vh.describe_tasks(VirtualHomeOptions(suite='eai')); "
        "print(any(m.startswith('virtualhome_eval.simulation') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
