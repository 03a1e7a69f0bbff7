"""The README's two commands: CI runs exactly the documented test command."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _bash_blocks(text: str) -> list[str]:
    return [b.strip() for b in re.findall(r"```bash\n(.*?)```", text, flags=re.S)]


def test_ci_runs_the_readme_test_command() -> None:
    blocks = _bash_blocks((ROOT / "README.md").read_text(encoding="utf-8"))
    test_command = blocks[1]
    assert "pytest" in test_command
    ci_lines = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert test_command in ci_lines


def test_main_job_is_offline_and_uses_the_reference_replanner() -> None:
    main_job = _bash_blocks((ROOT / "README.md").read_text(encoding="utf-8"))[0]
    assert "lera-flow run" in main_job
    assert "--model reference" in main_job
    assert "--pipeline none lera" in main_job
