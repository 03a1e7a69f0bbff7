"""Benchmark helper: run ``lera-flow`` from this checkout ("after") or from a base commit ("before").

``--before REF`` makes a ``git worktree`` of REF (e.g. ``main``) in a temporary
folder and runs ``python -m lera_flow`` from it with this interpreter's
packages; the editable install's finder (which would import this checkout) is
hidden by a ``sitecustomize`` put first on ``PYTHONPATH``. Not a test helper.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HIDE_EDITABLE = (
    "import sys\n"
    "sys.meta_path[:] = [f for f in sys.meta_path if 'editable' not in repr(f).lower()\n"
    "                    and 'editable' not in type(f).__module__.lower()]\n"
)


class Sides:
    """The commands and environments of each side; ``close()`` removes the worktree."""

    def __init__(self, before: str | None) -> None:
        self.names = ["after"]
        self._tmp: str | None = None
        self._tree: Path | None = None
        if before:
            self._tmp = tempfile.mkdtemp(prefix="lera-flow-before-")
            self._tree = Path(self._tmp) / "tree"
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(self._tree), before],
                           check=True)
            (Path(self._tmp) / "shim").mkdir()
            (Path(self._tmp) / "shim" / "sitecustomize.py").write_text(HIDE_EDITABLE)
            self.names = ["before", "after"]
            self.before_ref = before

    def env(self, side: str, base: dict[str, str]) -> dict[str, str]:
        if side == "after":
            return {**base, "PYTHONPATH": str(ROOT)}
        assert self._tmp is not None and self._tree is not None
        return {**base, "PYTHONPATH": os.pathsep.join([str(Path(self._tmp) / "shim"), str(self._tree)])}

    def cwd(self, side: str) -> str:
        return str(ROOT if side == "after" else self._tree)

    def lera_flow(self) -> list[str]:
        return [sys.executable, "-m", "lera_flow"]

    def close(self) -> None:
        if self._tree is not None:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(self._tree)], check=False)
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
