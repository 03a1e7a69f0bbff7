"""Load a stage spec file by name or path into a checked ``StageSpec``.

The YAML is parsed with positions (``lera_flow.yaml_source``), validated into
``StageSpec`` with located errors, and its template is compiled and checked
once (``lera_flow.stages.templates``), so a broken template fails at load
time, not in the middle of a run.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable

from lera_flow import resources
from lera_flow.errors import StageSpecError
from lera_flow.located_validation import parse_model
from lera_flow.lookup import not_found
from lera_flow.stages.stage_spec import StageSpec
from lera_flow.stages.templates import compile_stage_template, template_path
from lera_flow.yaml_source import display_path, load_yaml_source

SearchPath = Iterable[str | os.PathLike[str]]


def find_stage_spec(name_or_path: str, search_path: SearchPath = ()) -> Path | None:
    """The file for a stage spec name (``look``) or path (``my/look.yaml``), or None."""
    return resources.find("stages", name_or_path, tuple(search_path))


def load_stage_spec(name_or_path: str | os.PathLike[str], search_path: SearchPath = ()) -> StageSpec:
    """Load, validate and compile the stage spec ``name_or_path``."""
    search = tuple(search_path)
    path = find_stage_spec(os.fspath(name_or_path), search)
    if path is None:
        raise not_found("stage spec", os.fspath(name_or_path), resources.available("stages", search),
                        StageSpecError, near=Path(name_or_path).stem)
    return load_stage_spec_file(path)


_LOADED: dict[Path, tuple[tuple[int, int], StageSpec]] = {}


def load_stage_spec_file(path: Path) -> StageSpec:
    """Load the stage spec at ``path`` (no search); unchanged files come from a cache."""
    resolved = Path(path).resolve()
    try:
        stat = resolved.stat()
        stamp = (stat.st_mtime_ns, stat.st_size)
    except OSError:
        stamp = None
    hit = _LOADED.get(resolved)
    if stamp is not None and hit is not None and hit[0] == stamp:
        compile_stage_template(hit[1])  # re-checks the template file if it changed
        return hit[1]
    spec = _load_stage_spec_file(Path(path))
    if stamp is not None:
        _LOADED[resolved] = (stamp, spec)
    return spec


def _load_stage_spec_file(path: Path) -> StageSpec:
    source = load_yaml_source(path, error=StageSpecError)
    spec = parse_model(source, StageSpec, error=StageSpecError)
    spec = spec.model_copy(update={"source": path.resolve()})
    if resources.escapes_folder(spec.template):
        raise StageSpecError(
            f"template {spec.template!r} points outside the spec's folder",
            location=source.location(("template",)),
            expected="a file name or a relative path inside the folder of the spec, without '..'",
        )
    if not template_path(spec).is_file():
        raise StageSpecError(
            f"template file {spec.template!r} not found next to the spec",
            location=source.location(("template",)),
            got=display_path(template_path(spec)),
            expected="a Jinja2 file path relative to the spec file",
        )
    if spec.output == "text" and "reasks" in source.data:
        raise StageSpecError(
            "'reasks' only applies to stages whose output is a plan",
            location=source.location(("reasks",), at="key"),
            got="output: text",
        )
    reask_at = source.location(("reask_template",)) if "reask_template" in source.data else None
    compile_stage_template(spec, reask_location=reask_at)
    return spec
