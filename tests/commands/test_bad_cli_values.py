"""Every bad flag value or setting in ``tests/bad_inputs/cli/manifest.yaml`` is a one-line
error with exit 2: no traceback, and no run directory or cache created.

All cases run in one fresh interpreter under a 2 GiB address-space limit (one start-up,
not one per case), each in its own folder, with its own variables and its own stderr."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
CASES = yaml.safe_load((ROOT / "tests/bad_inputs/cli/manifest.yaml").read_text())
LIMITED = """
import contextlib, io, json, os, resource, sys, traceback
resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))  # 2 GiB: a run that expands first needs more
from lera_flow.cli import main
results = []
for folder, args, env in json.loads(sys.stdin.read()):
    os.chdir(folder)
    saved = {name: os.environ.get(name) for name in env}
    os.environ.update(env)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            code = main(args)
        except SystemExit as exc:
            code = exc.code
        except BaseException:
            traceback.print_exc()
            code = None
    for name, value in saved.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value
    results.append({"code": code, "stderr": err.getvalue()})
print(json.dumps(results))
"""


def case_args(case: dict, folder: Path) -> list[str]:
    args = [str(ROOT / a) if a.startswith("tests/") else a for a in case["args"]]
    if args[0] in ("run", "replan"):
        args += ["--cache-dir", str(folder / "cache")]
    if args[0] == "run":
        args += ["--out", str(folder / "run"), "--no-progress"]
    return args


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[Path, dict]]:
    """(the case's folder, its exit code and stderr) for every case, in manifest order."""
    folders = [tmp_path_factory.mktemp("bad-cli") for _ in CASES]
    jobs = [[str(folder), case_args(case, folder), case.get("env", {})] for folder, case in zip(folders, CASES)]
    done = subprocess.run([sys.executable, "-c", LIMITED], input=json.dumps(jobs), capture_output=True, text=True,
                          timeout=600, cwd=folders[0], env=dict(os.environ))
    assert done.returncode == 0, done.stderr[-2000:]
    return list(zip(folders, json.loads(done.stdout.strip().splitlines()[-1])))


@pytest.mark.parametrize("index", range(len(CASES)), ids=[" ".join(c["args"])[:60] for c in CASES])
def test_bad_value_is_one_line_exit_2(index: int, outcomes: list[tuple[Path, dict]]) -> None:
    case, (folder, done) = CASES[index], outcomes[index]
    assert done["code"] == 2, done["stderr"][-2000:]
    assert "Traceback" not in done["stderr"]
    lines = done["stderr"].strip().splitlines()
    assert len(lines) == (2 if case["args"][0] == "validate" else 1), done["stderr"]  # validate adds a count
    for fragment in case["message"]:
        assert fragment in lines[0]
    assert not (folder / "run").exists() and not (folder / "cache").exists()
