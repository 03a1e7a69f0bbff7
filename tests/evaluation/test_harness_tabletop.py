"""The harness against the real PyBullet tabletop env and the real pipeline runner.

Slow-ish end-to-end checks, kept few: the paper's Oracle row and the reference
upper bound over all 100 scenarios, --jobs 2 == --jobs 1, SIGKILL + --resume,
and Ctrl-C (SIGINT) leaving a resumable directory.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.run_spec import RunSpec

from tests.evaluation.independent import (
    assert_close, comparable_episodes, comparable_summary, recompute, summary_numbers,
)

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]

# Expected Oracle numbers under the official protocol: each of the first three place
# calls drops with p = 0.5 and the Oracle stops at the first reported failure, which
# gives E[SR] = 21.25 % and E[GCR] = 41/120 = 34.17 % (derived step by step in
# tests/envs/tabletop/test_protocol.py). The paper's Oracle row is 19.00 / 32.50.
PAPER_ORACLE_SR = 19.00
PAPER_ORACLE_GCR = 32.50
EXPECTED_ORACLE_SR = 21.25
EXPECTED_ORACLE_GCR = 41 / 120 * 100


def run(out: Path, **kw) -> RunSpec:  # type: ignore[no-untyped-def]
    base = dict(env="tabletop", pipelines=["none", "lera"], models=["reference"], out=str(out),
                progress=False, router={"cache_mode": "off"})
    base.update(kw)
    return RunSpec(**base)


def test_oracle_matches_the_paper_and_reference_reaches_the_upper_bound(tmp_path: Path) -> None:
    outcome = execute_run(run(tmp_path / "all", tasks="all", runs=10, jobs=2))
    rows = {r.pipeline: r for r in outcome.summary.rows}
    oracle, lera = rows["none"].metrics, rows["lera"].metrics
    assert oracle.episodes == lera.episodes == 100
    assert oracle.SR.low <= PAPER_ORACLE_SR <= oracle.SR.high
    assert oracle.GCR.low <= PAPER_ORACLE_GCR <= oracle.GCR.high
    assert oracle.SR.low <= EXPECTED_ORACLE_SR <= oracle.SR.high
    assert oracle.GCR.low <= EXPECTED_ORACLE_GCR <= oracle.GCR.high
    assert oracle.replanned == 0
    # the friction grasp leaves some dropped blocks where no pick holds them (docs/fidelity.md)
    assert lera.SR.value >= 90.0
    assert rows["lera"].usage.model_calls >= 3 * lera.replanned > 0
    assert_close(recompute(outcome.run_dir), summary_numbers(outcome.run_dir))


SMALL = dict(tasks="1,4,8", runs=3)


def test_jobs_2_equals_jobs_1(tmp_path: Path) -> None:
    one = execute_run(run(tmp_path / "one", jobs=1, **SMALL)).run_dir
    two = execute_run(run(tmp_path / "two", jobs=2, **SMALL)).run_dir
    assert comparable_episodes(one) == comparable_episodes(two)
    assert comparable_summary(one) == comparable_summary(two)
    assert_close(recompute(two), summary_numbers(two))


def _cli(out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "lera_flow", "run", "--env", "tabletop", "--pipeline", "none", "lera",
            "--model", "reference", "--tasks", "1,2,4,8", "--runs", "5", "--jobs", "2",
            "--cache-mode", "off", "--no-progress", "--out", str(out), *extra]


def _start_and_stop(out: Path, sig: int, min_lines: int) -> tuple[int, int]:
    proc = subprocess.Popen(_cli(out), cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    episodes = out / "episodes.jsonl"
    deadline = time.monotonic() + 120
    lines = 0
    while time.monotonic() < deadline and proc.poll() is None:
        if episodes.exists():
            lines = episodes.read_bytes().count(b"\n")
            if lines >= min_lines:
                break
        time.sleep(0.02)
    assert proc.poll() is None, "the run finished before it could be interrupted"
    os.killpg(proc.pid, sig)  # the whole group, like a terminal's Ctrl-C or a kill -9 of everything
    rc = proc.wait(timeout=60)
    return rc, lines


def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path: Path) -> None:
    total = 2 * 4 * 5
    killed = tmp_path / "killed"
    rc, _ = _start_and_stop(killed, signal.SIGKILL, min_lines=4)
    assert rc == -signal.SIGKILL
    left = (killed / "episodes.jsonl").read_bytes().count(b"\n")
    assert 4 <= left < total
    done = subprocess.run(_cli(killed, "--resume"), cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "report:" in done.stdout
    full = tmp_path / "full"
    subprocess.run(_cli(full), cwd=ROOT, check=True, capture_output=True, timeout=300)
    assert comparable_summary(killed) == comparable_summary(full)
    assert comparable_episodes(killed) == comparable_episodes(full)


def test_ctrl_c_stops_cleanly_and_the_run_resumes(tmp_path: Path) -> None:
    out = tmp_path / "ctrlc"
    rc, _ = _start_and_stop(out, signal.SIGINT, min_lines=3)
    assert rc == 130
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["episodes"] >= 3
    done = subprocess.run(_cli(out, "--resume"), cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads((out / "summary.json").read_text())["complete"] is True
