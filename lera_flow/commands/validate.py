"""``lera-flow validate FILE...``: check pipeline, stage spec and action schema files.

Each file's kind comes from its folder (``pipelines/``, ``stages/``,
``action_schemas/``) or else from its top-level keys. Prints ``ok: FILE`` for
a good file and the located error for a bad one; exit 2 if any is bad.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Literal

from lera_flow.errors import ConfigError, LeraFlowError
from lera_flow.yaml_source import load_yaml_source

FileKind = Literal["pipeline", "stage", "action-schema"]
_FOLDERS: dict[str, FileKind] = {
    "pipelines": "pipeline",
    "stages": "stage",
    "action_schemas": "action-schema",
}


def detect_kind(path: Path) -> FileKind:
    """What ``path`` holds, from its folder name or its top-level keys."""
    folder = path.resolve().parent.name
    if folder in _FOLDERS:
        return _FOLDERS[folder]
    data = load_yaml_source(path).data
    keys = set(data) if isinstance(data, dict) else set()
    if "stages" in keys:
        return "pipeline"
    if "template" in keys or {"inputs", "output"} <= keys:
        return "stage"
    if "actions" in keys:
        return "action-schema"
    raise ConfigError(
        f"cannot tell what kind of file {path} is",
        expected="a pipeline (has 'stages'), a stage spec (has 'template') or an action schema "
        "(has 'actions'), or a file inside pipelines/, stages/ or action_schemas/",
    )


def validate_file(path: Path, search_path: list[str]) -> FileKind:
    """Load ``path`` as its kind; raise the load error if it is wrong."""
    kind = detect_kind(path)
    if kind == "pipeline":
        from lera_flow.pipeline.loader import load_pipeline

        load_pipeline(path, search_path=search_path)
    elif kind == "stage":
        from lera_flow.stages.loader import load_stage_spec_file

        load_stage_spec_file(path)
    else:
        try:
            from lera_flow.schemas.action_schema import load_action_schema
        except ImportError as exc:  # the schema loader is an optional part of a partial install
            raise ConfigError(f"cannot check action schemas here: {exc}") from None
        load_action_schema(path, search_path)
    return kind


def main(args: argparse.Namespace) -> int:
    bad = 0
    for name in args.files:
        path = Path(name)
        try:
            if not path.is_file():
                raise ConfigError("file not found", expected="a YAML file")
            validate_file(path, list(args.search_path))
        except LeraFlowError as exc:
            bad += 1
            located = isinstance(exc, ConfigError) and exc.location is not None
            text = str(exc) if located else f"{name}: {exc}"
            print(f"error: {text}", file=sys.stderr)
        else:
            print(f"ok: {name}")
    if bad:
        print(f"{bad} of {len(args.files)} file(s) have errors", file=sys.stderr)
    return 2 if bad else 0
