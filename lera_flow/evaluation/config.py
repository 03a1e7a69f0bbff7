"""A run's ``run.json``: its ``RunSpec``, what the spec resolved to, and the resume check.

``RunConfig`` holds the spec exactly as the run used it (the router's settings
without any key, the environment's and the agent's options in full), the
tasks and runs it resolved to, and each pipeline x model as loaded (stages,
models, decoding, template hashes). ``--resume`` refuses a directory whose
experiment (``RunSpec.experiment()`` plus the resolution) differs and names
the field; jobs, executor, cache, timeouts and budget may change.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.errors import RunConfigMismatch, UserError
from lera_flow.evaluation.run_spec import RunSpec

RUN_FILE = "run.json"
CONFIG_VERSION = 2


class RunConfig(BaseModel):
    model_config = ConfigDict(frozen=True)

    version: int = CONFIG_VERSION
    spec: RunSpec
    tasks: list[int]
    runs: int
    seed_rule: str = "seed = 100 * task + run"
    resolved_pipelines: dict[str, Any] = Field(default_factory=dict)
    """'<pipeline> @ <model>' -> the loaded pipeline (stages, models, decoding, template hashes)
    and ``vision``: whether each model its stages send images to sees them (recorded, not
    compared on resume)."""
    provenance: dict[str, Any] = Field(default_factory=dict)

    def experiment(self) -> dict[str, Any]:
        """Everything that shapes the episode records, as JSON data."""
        pipelines = {key: {k: v for k, v in p.items() if k != "vision"} for key, p in self.resolved_pipelines.items()}
        return {**self.spec.experiment(), "tasks": self.tasks, "runs": self.runs,
                "seed_rule": self.seed_rule, "resolved_pipelines": pipelines}


def provenance() -> dict[str, Any]:
    from lera_flow import __version__

    info: dict[str, Any] = {
        "lera_flow": __version__,
        "python": platform.python_version(),
        "created_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "git_commit": _git_commit(),
    }
    for dist in ("pybullet", "litellm", "numpy", "pydantic"):
        try:
            from importlib.metadata import version

            info[dist] = version(dist)
        except Exception:  # not installed: leave it out
            pass
    return info


def _git_commit() -> str | None:
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=5, check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    commit = out.stdout.strip()
    return commit if out.returncode == 0 and commit else None


def load_run_config(run_dir: str | os.PathLike[str]) -> RunConfig | None:
    from lera_flow.atomic_files import storage_error

    path = Path(run_dir) / RUN_FILE
    if not path.exists():
        return None
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise storage_error(exc, path, doing="read") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: not a lera-flow run config (not UTF-8 text)") from None
    try:
        version = json.loads(text).get("version")
    except (ValueError, AttributeError):
        version = None
    if isinstance(version, int) and version < CONFIG_VERSION:
        raise UserError(f"{path}: made by an older lera-flow (run.json version {version}); it can be "
                        "read (compare, trace) but not resumed: start a new --out")
    try:
        return RunConfig.model_validate_json(text)
    except ValueError as exc:
        first = str(exc).strip().splitlines()
        raise UserError(f"{path}: not a lera-flow run config ({first[0] if first else exc})") from None


def write_run_config(run_dir: str | os.PathLike[str], config: RunConfig) -> None:
    from lera_flow.atomic_files import write_atomic

    write_atomic(Path(run_dir) / RUN_FILE, config.model_dump_json(indent=2) + "\n", fsync=True)


def _short(value: Any) -> str:
    text = json.dumps(value, sort_keys=True, default=str)
    return text if len(text) <= 120 else text[:117] + "..."


def _first_difference(old: Any, new: Any, path: str) -> tuple[str, Any, Any] | None:
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new), key=str):
            if key not in old or key not in new:
                return (f"{path}.{key}", old.get(key, "<absent>"), new.get(key, "<absent>"))
            found = _first_difference(old[key], new[key], f"{path}.{key}")
            if found:
                return found
        return None
    return None if old == new else (path, old, new)


def check_same_experiment(old: RunConfig, new: RunConfig, run_dir: str) -> None:
    """Raise ``RunConfigMismatch`` naming the first field where the experiments differ."""
    diff = _first_difference(old.experiment(), new.experiment(), "experiment")
    if diff is None:
        return
    field, was, now = diff
    raise RunConfigMismatch(
        f"cannot resume {run_dir}: {field} differs (run has {_short(was)}, now {_short(now)}); "
        "use the same options, or a new --out directory"
    )
