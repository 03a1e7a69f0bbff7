#!/usr/bin/env python3
"""Issue 23, build items 3 and 5: module moves and renames, as one re-runnable script.

Run from the repository root on a clean tree: ``python3 .wip/house_moves.py``.
Every move is a ``git mv``; then every tracked text file (found with ``git ls-files``,
so files other branches added are covered) has its references rewritten from the
tables below. Stdlib only. Fails loudly (exit 1) when a source path is missing, a
target exists or the tree has uncommitted changes; prints what it did.
"""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

# ---------------------------------------------------------------------------
# The tables
# ---------------------------------------------------------------------------

# (old path, new path): a module file or a whole package folder, moved with git mv.
MOVES: list[tuple[str, str]] = [
    # item 3, names that say what they hold
    ("lera_flow/options.py", "lera_flow/option_assignments.py"),       # a KEY=VALUE parser, not the options models
    ("lera_flow/config_models.py", "lera_flow/located_validation.py"),  # located pydantic errors, not models
    ("lera_flow/storage.py", "lera_flow/atomic_files.py"),              # atomic writes; beside two store.py
    ("lera_flow/schemas", "lera_flow/action_schemas"),                  # action schemas, not `lera-flow schema`
    ("lera_flow/evaluation/spec.py", "lera_flow/evaluation/run_spec.py"),
    ("lera_flow/stages/spec.py", "lera_flow/stages/stage_spec.py"),
    ("lera_flow/pipeline/spec.py", "lera_flow/pipeline/pipeline_spec.py"),
    ("lera_flow/router/limits.py", "lera_flow/router/provider_limits.py"),
    ("lera_flow/router/shared_limits.py", "lera_flow/router/run_limits.py"),
    ("lera_flow/evaluation/store.py", "lera_flow/evaluation/episode_log.py"),
    ("lera_flow/cache/store.py", "lera_flow/cache/response_store.py"),
    # item 3, VirtualHome: the three environments side by side, the data sources named,
    # the build-time generators in their own subpackage
    ("lera_flow/envs/virtualhome/base_env.py", "lera_flow/envs/virtualhome/env_base.py"),
    ("lera_flow/envs/virtualhome/env.py", "lera_flow/envs/virtualhome/env_chaos.py"),
    ("lera_flow/envs/virtualhome/graph_env.py", "lera_flow/envs/virtualhome/env_graph_tasks.py"),
    ("lera_flow/envs/virtualhome/dataset.py", "lera_flow/envs/virtualhome/chaos_dataset.py"),
    ("lera_flow/envs/virtualhome/graph.py", "lera_flow/envs/virtualhome/start_graph.py"),
    ("lera_flow/envs/virtualhome/eai.py", "lera_flow/envs/virtualhome/eai_material.py"),
    ("lera_flow/envs/virtualhome/eai_suite.py", "lera_flow/envs/virtualhome/eai_tasks.py"),
    ("lera_flow/envs/virtualhome/generate.py", "lera_flow/envs/virtualhome/datagen/chaos.py"),
    ("lera_flow/envs/virtualhome/generate_eai.py", "lera_flow/envs/virtualhome/datagen/eai_variants.py"),
    ("lera_flow/envs/virtualhome/generated.py", "lera_flow/envs/virtualhome/datagen/output.py"),
    ("lera_flow/envs/virtualhome/variants.py", "lera_flow/envs/virtualhome/datagen/changes.py"),
    # item 5, the HTTP pieces both servers share, in one room below both
    ("lera_flow/service/auth.py", "lera_flow/http_common/auth.py"),
    ("lera_flow/service/limits.py", "lera_flow/http_common/admission.py"),
    ("lera_flow/service/responses.py", "lera_flow/http_common/responses.py"),
    ("lera_flow/service/shutdown.py", "lera_flow/http_common/shutdown.py"),
    ("lera_flow/service/errors.py", "lera_flow/http_common/error_status.py"),  # not a second errors.py
    # the tests follow the modules they test (tests/<pkg>/test_<module>.py)
    ("tests/test_options.py", "tests/test_option_assignments.py"),
    ("tests/test_config_models.py", "tests/test_located_validation.py"),
    ("tests/test_storage.py", "tests/test_atomic_files.py"),
    ("tests/schemas", "tests/action_schemas"),
    ("tests/pipeline/test_spec.py", "tests/pipeline/test_pipeline_spec.py"),
    ("tests/router/test_limits.py", "tests/router/test_provider_limits.py"),
    ("tests/router/test_shared_limits.py", "tests/router/test_run_limits.py"),
    ("tests/evaluation/test_store.py", "tests/evaluation/test_episode_log.py"),
    ("tests/cache/test_store.py", "tests/cache/test_response_store.py"),
    ("tests/envs/virtualhome/test_dataset.py", "tests/envs/virtualhome/test_chaos_dataset.py"),
    ("tests/envs/virtualhome/test_env.py", "tests/envs/virtualhome/test_env_chaos.py"),
    ("tests/envs/virtualhome/test_graph_env.py", "tests/envs/virtualhome/test_env_graph_tasks.py"),
    ("tests/envs/virtualhome/test_graph.py", "tests/envs/virtualhome/test_start_graph.py"),
    ("tests/envs/virtualhome/test_eai.py", "tests/envs/virtualhome/test_eai_material.py"),
    ("tests/envs/virtualhome/test_eai_suite.py", "tests/envs/virtualhome/test_eai_tasks.py"),
    # kept flat (their parents[3] paths to docs/examples stay right), named after datagen/
    ("tests/envs/virtualhome/test_generate.py", "tests/envs/virtualhome/test_datagen_chaos.py"),
    ("tests/envs/virtualhome/test_generate_eai.py", "tests/envs/virtualhome/test_datagen_eai_variants.py"),
    ("tests/envs/virtualhome/test_variants.py", "tests/envs/virtualhome/test_datagen_changes.py"),
    ("tests/service/test_auth.py", "tests/http_common/test_auth.py"),
    ("tests/service/test_limits.py", "tests/http_common/test_admission.py"),
    ("tests/service/test_shutdown.py", "tests/http_common/test_shutdown.py"),
    ("tests/service/test_errors.py", "tests/http_common/test_error_status.py"),
]

# Definitions that leave a module for another (item 5: the error body every HTTP side reads).
# (old module, new module, names in file order, header of the new module)
EXTRACTS: list[tuple[str, str, list[str], str]] = [
    (
        "lera_flow.service.models",
        "lera_flow.http_common.error_body",
        ["Scalar", "ErrorDetail", "ErrorBody", "error_attributes"],
        '"""``ErrorBody``: the typed body of every refusal or failure on lera-flow\'s HTTP APIs.\n\n'
        "Both servers (``serve`` and ``serve-env``) answer errors with it and both clients\n"
        "(``lera_flow.client``, the remote environment) read it; its ``type`` is the library's\n"
        'exception class name. Imports neither FastAPI nor httpx.\n"""\n\n'
        "from __future__ import annotations\n\n"
        "from typing import Any, Union\n\n"
        "from pydantic import BaseModel, ConfigDict, Field\n\n"
        "from lera_flow.pipeline.result import StageRecord\n",
    ),
]

# New files (the packages the moves create), written only when absent.
NEW_FILES: dict[str, str] = {
    "lera_flow/http_common/__init__.py": (
        '"""HTTP pieces both lera-flow servers share (``serve`` and ``serve-env``), below both.\n\n'
        "Bearer tokens (``auth``), what a server admits (``admission``), the status and body of\n"
        "each error (``error_status``, ``error_body``), FastAPI handlers (``responses``) and the\n"
        "SIGTERM drain (``shutdown``). FastAPI is imported only by the modules that need it.\n"
        '"""\n'
    ),
    "lera_flow/envs/virtualhome/datagen/__init__.py": (
        '"""Build-time generators of the VirtualHome data files; nothing here runs in an episode.\n\n'
        "``python -m lera_flow.envs.virtualhome.datagen.chaos`` rewrites ``data/chaos_v1.json`` and\n"
        "``python -m lera_flow.envs.virtualhome.datagen.eai_variants`` ``data/eai_chaos_v1.json``\n"
        "(``--check`` compares bytes); both need eai-eval.\n"
        '"""\n'
    ),
    "tests/http_common/__init__.py": "",
}

# Type and constant renames: (module defining it, after the moves; old; new; rewrite in docs).
SYMBOLS: list[tuple[str, str, str, bool]] = [
    ("lera_flow.evaluation.runtime", "RunPlan", "RunRecipe", True),            # an executor's recipe, not a plan
    ("lera_flow.evaluation.executors.base", "WorkerPlan", "WorkerRecipe", True),
    ("lera_flow.evaluation.harness", "_PreparedPlan", "_PreparedRecipe", True),
    ("lera_flow.agent.episode", "ORACLE", "ORACLE_PIPELINE", False),            # the Oracle pipeline's name, "none"
]

# Literal text edits after the rewrite (prose the tables cannot know): (path, old, new).
TEXT_EDITS: list[tuple[str, str, str]] = [
    ("README.md", "`stages`, `schemas`, `router`", "`stages`, `action_schemas`, `router`"),
    ("lera_flow/action_schemas/prompting.py", "``schemas.calls``", "``action_schemas.calls``"),
    (
        "lera_flow/envs/virtualhome/datagen/output.py",
        "(``generate`` for the ChaOS suite, ``generate_eai`` for the EAI\nvariants)",
        "(``chaos`` for the ChaOS suite, ``eai_variants`` for the EAI\nvariants)",
    ),
    (
        "lera_flow/service/models.py",
        "``ReplanResponse`` what it gets back; ``ErrorBody`` every refusal or failure\n"
        "(its ``type`` is the library's exception class name). The client",
        "``ReplanResponse`` what it gets back; an error is an ``ErrorBody``\n"
        "(``lera_flow.http_common.error_body``). The client",
    ),
]

# Renames decided against (one line each, why):
DECLINED = [
    "Plan: the robot's plan keeps its name; the executor recipes beside it are renamed instead",
    "envs/virtualhome/options.py, tabletop/options.py, remote/options.py: each holds its env's options model",
    "service/models.py: stays the service's request/response bodies; only the shared ErrorBody moves",
    "envs/virtualhome/task_file.py, graph_tasks.py: already say what they hold",
    "the `lera-flow schema` command: user-facing; the package is renamed instead",
    "lera_flow/http (a package named http): would shadow the standard library when run from the folder",
]

# Files never rewritten: this script and recorded data.
SKIP = re.compile(r"^(\.wip/|tests/cassettes/.*\.jsonl$|.*\.(png|jpg|jpeg|gif|stl|obj|urdf|pkl|npz)$)")
TEXT_SUFFIXES = {".py", ".md", ".toml", ".txt", ".cfg", ".ini", ".yaml", ".yml", ".j2", ".html", ".sh", ".json", ""}

# ---------------------------------------------------------------------------


def die(message: str) -> None:
    print(f"house_moves: {message}", file=sys.stderr)
    sys.exit(1)


def git(*args: str) -> str:
    return subprocess.run(["git", *args], check=True, capture_output=True, text=True).stdout


def dotted(path: str) -> str:
    return path.removesuffix(".py").replace("/", ".")


def module_table() -> list[tuple[str, str]]:
    """(old dotted name, new dotted name) of every moved module or package under lera_flow/."""
    table = [(dotted(o), dotted(n)) for o, n in MOVES if o.startswith("lera_flow/")]
    for old_mod, new_mod, names, _ in EXTRACTS:
        table += [(f"{old_mod}.{name}", f"{new_mod}.{name}") for name in names]
    return sorted(table, key=lambda pair: -len(pair[0]))


MODULES = module_table()
SYMBOL_MOVES = {(old, name): new for old, new, names, _ in EXTRACTS for name in names}
DOTTED_RE = re.compile(r"(?<![\w.])(" + "|".join(re.escape(o) for o, _ in MODULES) + r")(?![\w])")


def map_module(name: str) -> str:
    """The new dotted name of a module (or of something inside one), by its longest moved prefix."""
    for old, new in MODULES:
        if name == old or name.startswith(old + "."):
            return new + name[len(old):]
    return name


def before_moves(module: str) -> str:
    """The file a module (named as it is after the moves) is in before them."""
    for old, new in MODULES:
        if module == new or module.startswith(new + "."):
            module = old + module[len(new):]
            break
    return module.replace(".", "/") + ".py"


def path_table() -> list[tuple[str, str]]:
    """(old, new) paths: whole ones, and for lera_flow/ the short forms docs use (``evaluation/spec.py``)."""
    table = []
    for old, new in MOVES:
        table.append((old, new))
        if old.startswith("lera_flow/"):
            short_old, short_new = old[len("lera_flow/"):], new[len("lera_flow/"):]
            if not old.endswith(".py"):  # a folder's short form only with its slash: ``schemas/``
                short_old, short_new = short_old + "/", short_new + "/"
            table.append((short_old, short_new))
    return sorted(table, key=lambda pair: -len(pair[0]))


PATHS = path_table()
PATH_RE = re.compile(r"(?<![\w/.-])(" + "|".join(re.escape(o) for o, _ in PATHS) + r")(?![\w-])")
PATH_MAP = dict(PATHS)

FROM_RE = re.compile(
    r"^(?P<indent>[ \t]*)from[ \t]+(?P<mod>\.*[\w.]*)[ \t]+import[ \t]+"
    r"(?P<names>\([^)]*\)|[^\n#(]*?)(?P<tail>[ \t]*(?:#[^\n]*)?)$",
    re.M,
)


def package_of(path: str) -> str:
    """The dotted package a module file belongs to (its folder)."""
    return ".".join(path.split("/")[:-1])


def resolve(mod: str, package: str) -> str:
    """A relative module name (``.b``, ``..a.b``) made absolute against ``package``."""
    dots = len(mod) - len(mod.lstrip("."))
    if not dots:
        return mod
    base = package.split(".")[: len(package.split(".")) - (dots - 1)]
    rest = mod[dots:]
    return ".".join(base + ([rest] if rest else []))


def rewrite_from(match: re.Match[str], old_package: str, new_package: str,
                 notes: list[str], aliases: dict[str, str]) -> str:
    """One ``from X import a, b`` statement: each name imported from where it lives after the moves."""
    indent, mod, names_text, tail = match["indent"], match["mod"], match["names"], match["tail"]
    absolute = resolve(mod, old_package)
    if not absolute.startswith("lera_flow"):
        return match[0]
    inner = re.sub(r"#[^\n]*", "", names_text.strip())
    items = [n.strip() for n in inner.strip("()").split(",") if n.strip()]
    groups: dict[str, list[str]] = {}
    for item in items:
        name, _, alias = (part.strip() for part in item.partition(" as "))
        if (absolute, name) in SYMBOL_MOVES:
            groups.setdefault(SYMBOL_MOVES[(absolute, name)], []).append(item)
            continue
        if name == "*":
            groups.setdefault(map_module(absolute), []).append(item)
            continue
        target, new_name = map_module(f"{absolute}.{name}").rsplit(".", 1)
        if new_name != name and not alias:
            aliases[name] = new_name  # a moved submodule imported by its name
        groups.setdefault(target, []).append(new_name + (f" as {alias}" if alias else ""))
    relative_moved = mod.startswith(".") and old_package != new_package
    if groups == {absolute: items} and not relative_moved:
        return match[0]
    out = []
    for target, names in groups.items():
        line = f"{indent}from {target} import {', '.join(names)}"
        if len(line) > 110:
            line = f"{indent}from {target} import (\n" + "".join(f"{indent}    {n},\n" for n in names) + f"{indent})"
        out.append(line)
    out[-1] += tail
    notes.append(f"from {mod} import -> {', '.join(groups)}")
    return "\n".join(out)


def rewrite_text(path: str, text: str, moved_back: dict[str, str]) -> tuple[str, list[str]]:
    notes: list[str] = []
    if path.endswith(".py"):
        old_package, new_package = package_of(moved_back.get(path, path)), package_of(path)
        aliases: dict[str, str] = {}
        text = FROM_RE.sub(lambda m: rewrite_from(m, old_package, new_package, notes, aliases), text)
        for old, new in aliases.items():
            # ``from lera_flow.envs.virtualhome import eai`` became ``... import eai_material``:
            # the file's uses of the bare module name follow.
            text, n = re.subn(rf"(?<![\w.'\"/=-]){re.escape(old)}(?=\.\w|[,)])", new, text)
            if n:
                notes.append(f"module name {old} -> {new} ({n}x)")
    text, n = DOTTED_RE.subn(lambda m: map_module(m[1]), text)
    if n:
        notes.append(f"dotted names ({n}x)")
    text, n = PATH_RE.subn(lambda m: PATH_MAP[m[1]], text)
    if n:
        notes.append(f"paths ({n}x)")
    if notes and path.endswith(".py"):
        text = sort_imports(text)
    return text, notes


LERA_IMPORT_RE = re.compile(r"^([ \t]*)from (lera_flow[\w.]*) import [^()\n]+$")


def sort_imports(text: str) -> str:
    """Each run of one-line ``from lera_flow... import`` statements back in module order."""
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        match = LERA_IMPORT_RE.match(lines[i])
        j = i
        while j < len(lines) and (m := LERA_IMPORT_RE.match(lines[j])) and m[1] == (match[1] if match else None):
            j += 1
        if j - i > 1:
            lines[i:j] = sorted(lines[i:j], key=lambda line: LERA_IMPORT_RE.match(line)[2])
        i = max(j, i + 1)
    return "\n".join(lines)


def extract(old_mod: str, new_mod: str, names: list[str], header: str) -> None:
    src = Path(map_module(old_mod).replace(".", "/") + ".py")
    dst = Path(new_mod.replace(".", "/") + ".py")
    if dst.exists():
        die(f"{dst} exists already")
    text = src.read_text()
    lines = text.splitlines(keepends=True)
    tree = ast.parse(text)
    spans = {}
    for node in tree.body:
        found = getattr(node, "name", None)
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name):
            found = node.targets[0].id
        if found in names:
            start = min([node.lineno] + [d.lineno for d in getattr(node, "decorator_list", [])])
            spans[found] = (start - 1, node.end_lineno)
    missing = [n for n in names if n not in spans]
    if missing:
        die(f"{src}: no top-level {', '.join(missing)} to move to {dst}")
    parts = ["".join(lines[a:b]).rstrip() + "\n" for a, b in (spans[n] for n in names)]
    keep = [line for i, line in enumerate(lines) if not any(a <= i < b for a, b in spans.values())]
    rest = re.sub(r"\n{3,}", "\n\n\n", "".join(keep)).rstrip() + "\n"
    body = "".join(("\n\n" if part.startswith(("class", "def", "@")) else "\n") + part for part in parts)
    dst.write_text(header + body)
    src.write_text(rest)
    git("add", str(dst), str(src))
    print(f"moved {', '.join(names)}: {src} -> {dst}")


def symbol_scope(files: list[str], module: str, old: str, docs: bool) -> list[str]:
    """Files that define or import the symbol, name it through its module or in a docstring, and docs if asked."""
    last = module.rsplit(".", 1)[-1]
    defining = module.replace(".", "/") + ".py"
    imports = re.compile(rf"from[ \t]+{re.escape(module)}[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)")
    out = []
    for path in files:
        if path.endswith(".md") and docs:
            out.append(path)
            continue
        if not path.endswith(".py"):
            continue
        text = Path(path).read_text()
        if path == defining or re.search(rf"\b{re.escape(last)}\.{re.escape(old)}\b", text) or any(
            re.search(rf"\b{re.escape(old)}\b", m[1]) for m in imports.finditer(text)
        ) or re.search(rf"``{re.escape(old)}\b", text):  # named in a docstring: ``RunPlan``
            out.append(path)
    return out


def main() -> None:
    root = Path(git("rev-parse", "--show-toplevel").strip())
    if Path.cwd().resolve() != root.resolve():
        die(f"run from the repository root ({root})")
    if git("status", "--porcelain", "--untracked-files=no").strip():
        die("the tree has uncommitted changes; commit or stash them first")
    for old, new in MOVES:
        if not Path(old).exists():
            die(f"source path missing: {old} (already moved, or renamed on main? fix the MOVES table)")
        target = Path(new)
        if target.is_dir() and all("__pycache__" in p.parts for p in target.rglob("*") if p.is_file()):
            shutil.rmtree(target)  # only bytecode left behind by an earlier run that was reset
        if target.exists():
            die(f"target exists: {new}")
    for old_mod, new_mod, names, _ in EXTRACTS:
        text = Path(before_moves(old_mod)).read_text()
        missing = [n for n in names if not re.search(rf"^(class|def)?\s*{re.escape(n)}\b", text, re.M)]
        if missing:
            die(f"{before_moves(old_mod)} defines no {', '.join(missing)} (EXTRACTS table)")
    for module, old, _, _ in SYMBOLS:
        if not re.search(rf"^(class|def)?\s*{re.escape(old)}\b", Path(before_moves(module)).read_text(), re.M):
            die(f"{before_moves(module)} defines no {old} (SYMBOLS table)")
    for old, new in MOVES:
        Path(new).parent.mkdir(parents=True, exist_ok=True)
        git("mv", old, new)
        print(f"git mv {old} {new}")
    for path, content in NEW_FILES.items():
        if not Path(path).exists():
            Path(path).write_text(content)
            git("add", path)
            print(f"created {path}")
    for spec in EXTRACTS:
        extract(*spec)

    # where each file was before the moves (relative imports resolve against that)
    moved_back: dict[str, str] = {}
    for old, new in MOVES:
        for path in git("ls-files", "--", new).splitlines():
            moved_back[path] = old + path[len(new):]
    files = [f for f in git("ls-files").splitlines() if not SKIP.match(f) and Path(f).is_file()
             and Path(f).suffix in TEXT_SUFFIXES]
    changed = 0
    for path in files:
        try:
            text = Path(path).read_text()
        except UnicodeDecodeError:
            continue
        new, notes = rewrite_text(path, text, moved_back)
        if new != text:
            Path(path).write_text(new)
            changed += 1
            print(f"rewrote {path}: {'; '.join(notes)}")
    for module, old, new_name, docs in SYMBOLS:
        for path in symbol_scope(files, module, old, docs):
            text = Path(path).read_text()
            new, n = re.subn(rf"\b{re.escape(old)}\b", new_name, text)
            if n:
                Path(path).write_text(new)
                print(f"renamed {old} -> {new_name} in {path} ({n}x)")
    warnings = []
    for path, old, new in TEXT_EDITS:  # prose: a miss is a warning, the moves stand
        text = Path(path).read_text() if Path(path).is_file() else ""
        if old not in text:
            warnings.append(f"WARNING: {path}: text to edit not found, edit it by hand: {old[:70]!r}")
            print(warnings[-1])
            continue
        Path(path).write_text(text.replace(old, new))
        print(f"edited {path}")
    git("add", "-u")
    leftovers = [f for f in git("ls-files").splitlines() if f.endswith(".py") and not SKIP.match(f)
                 and DOTTED_RE.search(Path(f).read_text())]
    if leftovers:
        die(f"old module names still in: {', '.join(leftovers)}")
    print(f"house_moves: {len(MOVES)} moves, {len(EXTRACTS)} extracts, {changed} files rewritten. "
          "Declined: " + " | ".join(DECLINED))
    for warning in warnings:
        print(warning, file=sys.stderr)


if __name__ == "__main__":
    main()
