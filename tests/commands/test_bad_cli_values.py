"""Every bad flag value or setting in ``tests/bad_inputs/cli/manifest.yaml`` is a one-line
error with exit 2: no traceback, and no run directory or cache created."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
CASES = yaml.safe_load((ROOT / "tests/bad_inputs/cli/manifest.yaml").read_text())
LIMITED = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))  # 2 GiB: a run that expands first needs more
from lera_flow.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("case", CASES, ids=lambda c: " ".join(c["args"])[:60])
def test_bad_value_is_one_line_exit_2(case: dict, tmp_path: Path) -> None:
    args = [str(ROOT / a) if a.startswith("tests/") else a for a in case["args"]]
    if args[0] in ("run", "replan"):
        args += ["--cache-dir", str(tmp_path / "cache")]
    if args[0] == "run":
        args += ["--out", str(tmp_path / "run"), "--no-progress"]
    env = {**os.environ, **case.get("env", {})}
    done = subprocess.run([sys.executable, "-c", LIMITED, *args], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path, env=env)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == (2 if args[0] == "validate" else 1), done.stderr  # validate adds a count
    for fragment in case["message"]:
        assert fragment in lines[0]
    assert not (tmp_path / "run").exists() and not (tmp_path / "cache").exists()
