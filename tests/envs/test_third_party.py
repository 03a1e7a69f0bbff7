"""A third-party environment, installed as its own distribution, is found by entry point and runs."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "third_party_env"


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:  # type: ignore[no-untyped-def]
    target = tmp_path_factory.mktemp("site")
    source = tmp_path_factory.mktemp("src") / "toy"
    shutil.copytree(PACKAGE, source)  # the build writes next to its sources: keep the checkout clean
    done = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--no-index",
         "--target", str(target), str(source)],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert list(target.glob("lera_flow_toy_env-*.dist-info"))  # a real installed distribution
    return target


def lera_flow(site: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(site)}
    return subprocess.run([sys.executable, "-m", "lera_flow", *args], capture_output=True, text=True,
                          timeout=300, cwd=cwd, env=env)


def test_the_environment_is_listed_and_runs_with_the_agent_loop(installed: Path, tmp_path: Path) -> None:
    listing = lera_flow(installed, "envs", "--json", cwd=tmp_path)
    assert listing.returncode == 0, listing.stderr
    names = [e["name"] for e in json.loads(listing.stdout)["environments"]]
    assert "toy" in names and "tabletop" in names
    run = lera_flow(installed, "run", "--env", "toy", "--pipeline", "none", "ra", "--model", "reference",
                    "--jobs", "2", "--cache-mode", "off", "--no-progress", "--out", "r", cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    records = [json.loads(line) for line in (tmp_path / "r" / "episodes.jsonl").read_text().splitlines()]
    by_agent = {(r["pipeline"], r["run"]): r for r in records}
    assert len(records) == 4  # runs_per_task comes from the entry
    assert not by_agent[("none", 0)]["success"]  # the Oracle cannot recover the drop
    assert by_agent[("ra", 0)]["success"] and by_agent[("ra", 0)]["replans"]


def test_without_the_distribution_the_environment_is_unknown(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-m", "lera_flow", "tasks", "--env", "toy"], capture_output=True,
                          text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 2 and "unknown environment 'toy'" in done.stderr
