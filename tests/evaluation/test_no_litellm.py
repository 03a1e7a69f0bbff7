"""A run that calls no provider imports no litellm: not the CLI, the fork server or a worker.

A stand-in ``litellm`` package first on ``PYTHONPATH`` writes the importing
process's pid to a marker file; the run must leave the file absent. The same
stand-in is seen by a process that does import litellm, so the check can fail.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
STAND_IN = '''
import os
with open(os.environ["LERA_FLOW_TEST_LITELLM_MARKER"], "a") as marker:
    marker.write(f"{os.getpid()}\\n")
raise ImportError("the test's stand-in litellm")
'''


def _environment(tmp_path: Path) -> tuple[dict[str, str], Path]:
    package = tmp_path / "stand_in" / "litellm"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text(STAND_IN)
    marker = tmp_path / "litellm-imported-by"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(package.parent), str(ROOT)]),
           "LERA_FLOW_TEST_LITELLM_MARKER": str(marker)}
    return env, marker


def test_the_stand_in_reports_an_import(tmp_path: Path) -> None:
    env, marker = _environment(tmp_path)
    code = "from lera_flow.router.litellm_provider import import_litellm\ntry:\n    import_litellm()\nexcept ImportError:\n    pass"
    subprocess.run([sys.executable, "-c", code], env=env, check=True, timeout=60)
    assert marker.read_text().split()


@pytest.mark.parametrize("pipeline", ["none", "lera"])
def test_a_reference_run_on_two_workers_imports_no_litellm(tmp_path: Path, pipeline: str) -> None:
    env, marker = _environment(tmp_path)
    out = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, "-m", "lera_flow", "run", "--env", "tabletop", "--pipeline", pipeline,
         "--model", "reference", "--tasks", "1,2", "--runs", "1", "--jobs", "2", "--no-progress",
         "--cache-mode", "off", "--out", str(out)],
        env=env, capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert len((out / "episodes.jsonl").read_text().splitlines()) == 2
    assert not marker.exists(), f"litellm was imported by pids {marker.read_text().split()}"
