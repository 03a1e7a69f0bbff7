"""Where shipped and user data files are found.

Pipelines, stage specs and action schemas are looked up by name in, in order:
directories given with ``--search-path``, those in ``LERA_FLOW_PATH``
(``:``-separated), then the copies shipped with the package. A search
directory may hold the three kinds in ``pipelines/``, ``stages/`` and
``action_schemas/`` subfolders, or the files directly.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable, Literal

DataKind = Literal["pipelines", "stages", "action_schemas"]

_PACKAGE_DIR = Path(__file__).resolve().parent
_CHECKOUT_DIR = _PACKAGE_DIR.parent


def shipped_dir(kind: DataKind) -> Path:
    """The shipped folder for ``kind``: inside the wheel, or the checkout's top level."""
    bundled = _PACKAGE_DIR / "_data" / kind
    if bundled.is_dir():
        return bundled
    return _CHECKOUT_DIR / kind


def search_dirs(kind: DataKind, extra: Iterable[str | os.PathLike[str]] = ()) -> list[Path]:
    """Directories searched for ``kind``, highest priority first."""
    roots = [Path(p) for p in extra]
    env = os.environ.get("LERA_FLOW_PATH", "")
    roots += [Path(p) for p in env.split(os.pathsep) if p]
    dirs: list[Path] = []
    for root in roots:
        sub = root / kind
        dirs.append(sub if sub.is_dir() else root)
    dirs.append(shipped_dir(kind))
    return dirs


def escapes_folder(reference: str) -> bool:
    """True for a file reference that is absolute or climbs out with ``..``: stage specs
    name their template, and pipelines their stages, inside their own folders."""
    path = Path(reference)
    return path.is_absolute() or reference.startswith("~") or ".." in path.parts


def find(kind: DataKind, name: str, extra: Iterable[str | os.PathLike[str]] = ()) -> Path | None:
    """Resolve a name (``lera``) or a path (``my/lera.yaml``) to a file, or None."""
    as_path = Path(name)
    if as_path.suffix in (".yaml", ".yml") and as_path.is_file():
        return as_path
    for directory in search_dirs(kind, extra):
        for suffix in (".yaml", ".yml"):
            candidate = directory / f"{name}{suffix}"
            if candidate.is_file():
                return candidate
    return None


def available(kind: DataKind, extra: Iterable[str | os.PathLike[str]] = ()) -> list[str]:
    """Names of every file of ``kind`` on the search path (for did-you-mean)."""
    names: set[str] = set()
    for directory in search_dirs(kind, extra):
        if directory.is_dir():
            names.update(p.stem for p in directory.glob("*.y*ml"))
    return sorted(names)
