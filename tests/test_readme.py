"""The README's two commands: CI runs exactly the documented test command."""

from __future__ import annotations

import re

import pytest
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


def test_the_serve_curl_example_works_as_written(tmp_path: Path) -> None:
    """Runs the README's ``lera-flow serve`` block: its token line, its serve command (on a free
    port instead of 8080, which a parallel run may hold) and its curl command, unchanged otherwise."""
    import json
    import os
    import shlex
    import subprocess

    from tests.servers import ServerProcess

    block = next(b for b in _bash_blocks((ROOT / "README.md").read_text(encoding="utf-8")) if "curl" in b)
    lines = block.replace("\\\n", " ").splitlines()
    export = next(line for line in lines if line.startswith("export LERA_FLOW_TOKEN="))
    serve = shlex.split(next(line for line in lines if " serve " in line).split("&")[0])
    curl = next(line for line in lines if line.startswith("curl "))
    token = subprocess.run(["bash", "-c", f"{export} && echo $LERA_FLOW_TOKEN"], capture_output=True,
                           text=True, check=True).stdout.strip()
    assert serve[:2] == [".venv/bin/lera-flow", "serve"] and "127.0.0.1:8080" in curl
    env = {"LERA_FLOW_TOKEN": token}
    with ServerProcess("serve", *serve[2:], env=env, cwd=tmp_path) as server:
        done = subprocess.run(["bash", "-c", curl.replace("http://127.0.0.1:8080", server.url)], cwd=ROOT,
                              env={**os.environ, **env}, capture_output=True, text=True, timeout=120)
        assert server.stop() == 0
    answer = json.loads(done.stdout)
    assert answer["plan"] == ("[locate('cyan block'), pick('cyan block'), locate('red bowl'), "
                              "place('red bowl'), done()]")
    assert [s["stage"] for s in answer["stages"]] == ["look", "explain", "replan"]
    assert {"actions", "usage", "cost", "cache_hit"} <= set(answer)


def test_the_python_example_runs_as_written() -> None:
    """Runs the README's Python block unchanged, from the checkout, in a fresh interpreter
    (its cache goes to the test's own folder, so the checkout gets no file), and checks what it prints."""
    import subprocess
    import sys

    block = re.search(r"```python\n(.*?)```", (ROOT / "README.md").read_text(encoding="utf-8"), flags=re.S)
    assert block is not None
    before = sorted(p.name for p in ROOT.iterdir())
    done = subprocess.run([sys.executable, "-c", block.group(1)], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    printed = done.stdout.strip()
    assert printed == "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
    assert printed in block.group(1)  # the comment in the README shows what it prints
    assert sorted(p.name for p in ROOT.iterdir()) == before


def test_the_python_api_says_what_the_reference_model_needs() -> None:
    import lera_flow
    from lera_flow.errors import UsageError

    with pytest.raises(UsageError, match="hints="):
        lera_flow.replan(instruction="put the cyan block in the red bowl", image=ROOT / "docs/frames/tabletop_after_drop.png",
                         plan="locate('cyan block'), pick('cyan block'), place('red bowl'), done()",
                         failed_action="place('red bowl')", model="reference")
    with pytest.raises(UsageError, match="plan"):
        lera_flow.replan(instruction="x", image=ROOT / "docs/frames/tabletop_after_drop.png",
                         plan="pick('cyan block'), done()", model="reference", hints={"facts": []})
