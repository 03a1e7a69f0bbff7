"""Start-up stays light: ``--help`` and the config commands never import litellm or pybullet."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("litellm", "pybullet", "ray", "fastapi", "uvicorn")


def _imported_modules(*args: str) -> set[str]:
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "lera_flow", *args],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )
    names = set()
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            names.add(line.rsplit("|", 1)[1].strip())
    assert names, proc.stderr[-2000:]
    return names


@pytest.mark.parametrize(
    "args",
    [("--help",), ("show", "lera"), ("validate", "pipelines/lera.yaml", "stages/look.yaml"),
     ("render", "lera", "--stage", "look", "--example"), ("schema", "stage")],
    ids=["help", "show", "validate", "render", "schema"],
)
def test_no_heavy_imports(args: tuple[str, ...]) -> None:
    names = _imported_modules(*args)
    heavy = sorted(n for n in names if n.split(".")[0] in HEAVY)
    assert heavy == []
    assert "lera_flow.cli" in names  # the measurement itself works
