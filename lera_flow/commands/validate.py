"""``lera-flow validate PATH...``: check pipelines, stage specs, templates and action schemas.

Each YAML file's kind comes from its folder (``pipelines/``, ``stages/``,
``action_schemas/``) or else from its top-level keys; a ``.j2`` template is
checked through the stage spec that uses it (or, without one, on its own); a
folder is checked file by file. A file is loaded exactly as a run loads it, and
a pipeline's stages are rendered with the built-in example as ``render --example``
renders them, so what ``render`` refuses, ``validate`` refuses. Prints ``ok: FILE``
for a good file and every located problem of a bad one, each once; exit 2 if any is bad.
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


CHECKED_SUFFIXES = (".yaml", ".yml", ".j2")


def expand(paths: list[str]) -> list[Path]:
    """The files to check: each file as given, each folder's YAML and template files."""
    out: list[Path] = []
    for name in paths:
        path = Path(name)
        if path.is_dir():
            found = sorted(p for p in path.rglob("*") if p.suffix in CHECKED_SUFFIXES and p.is_file())
            if not found:
                raise ConfigError(f"{name}: a folder with no .yaml, .yml or .j2 file to check")
            out += found
        else:
            out.append(path)
    return out


def validate_template(path: Path) -> str:
    """Check a ``.j2`` file through every stage spec beside it that names it, else on its own."""
    from lera_flow.stages.loader import load_stage_spec_file

    users = []
    for candidate in sorted(path.parent.glob("*.y*ml")):
        try:
            data = load_yaml_source(candidate).data
        except ConfigError:
            continue
        if isinstance(data, dict) and data.get("template") == path.name:
            users.append(candidate)
    for spec in users:
        load_stage_spec_file(spec)
    if users:
        return "template of " + ", ".join(p.name for p in users)
    from lera_flow.stages.templates import check_template_text

    check_template_text(path)
    return "template (no stage spec beside it names it: syntax, tags and filters checked)"


def validate_file(path: Path, search_path: list[str]) -> str:
    """Load ``path`` as its kind; raise the load error if it is wrong."""
    if path.suffix == ".j2":
        return validate_template(path)
    kind = detect_kind(path)
    if kind == "pipeline":
        from lera_flow.pipeline.examples import check_example_renders
        from lera_flow.pipeline.loader import load_pipeline

        check_example_renders(load_pipeline(path, search_path=search_path), search_path)
    elif kind == "stage":
        from lera_flow.stages.loader import load_stage_spec_file

        load_stage_spec_file(path)
    else:
        try:
            from lera_flow.action_schemas.schema_file import load_action_schema
        except ImportError as exc:  # the schema loader is an optional part of a partial install
            raise ConfigError(f"cannot check action schemas here: {exc}") from None
        load_action_schema(path, search_path)
    return kind


def problem_lines(exc: LeraFlowError, name: str) -> list[str]:
    """Every problem ``exc`` carries, one full line each (a located one starts with its place)."""
    problems = exc.problems if isinstance(exc, ConfigError) and exc.problems else (exc,)
    return [str(p) if isinstance(p, ConfigError) and p.location is not None else f"{name}: {p}" for p in problems]


def main(args: argparse.Namespace) -> int:
    bad = 0
    files = expand(list(args.files))
    shown: dict[str, str] = {}
    """Each problem printed so far -> the file it was printed for (a template's problem is
    also the problem of its stage spec and of every pipeline that uses it: shown once)."""
    for path in files:
        name = str(path)
        try:
            if not path.is_file():
                raise ConfigError("file not found", expected="a YAML or .j2 file, or a folder")
            validate_file(path, list(args.search_path))
        except LeraFlowError as exc:
            bad += 1
            for line in problem_lines(exc, name):
                if line in shown:
                    print(f"error: {name}: the problem shown above for {shown[line]}", file=sys.stderr)
                else:
                    shown[line] = name
                    print(f"error: {line}", file=sys.stderr)
        else:
            print(f"ok: {name}")
    if bad:
        print(f"{bad} of {len(files)} file(s) have errors", file=sys.stderr)
    return 2 if bad else 0
