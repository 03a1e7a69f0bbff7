"""Compile stage templates once, in a sandbox, and check them before any render.

A stage template is one Jinja2 file with a ``{% block system %}`` (optional)
and a ``{% block user %}``. Compilation happens in an immutable
``SandboxedEnvironment`` with ``StrictUndefined`` and is cached per file;
static checks catch syntax errors, variables that are not stage inputs,
private-attribute access and image inputs that are never placed. Rendering
is ``lera_flow.stages.render``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

import jinja2
from jinja2 import meta, nodes

from lera_flow.action_schemas.plan import Plan
from lera_flow.errors import SourceLocation, TemplateError
from lera_flow.lookup import closest
from lera_flow.stages.sandbox import BoundedSandbox, guard_loops, make_sandbox
from lera_flow.stages.stage_spec import StageSpec
from lera_flow.yaml_source import display_path

BLOCKS = ("system", "user")
IMAGE_FUNCTION = "image_part"
"""The template function that places an image input: ``{{ image_part(image) }}``."""
REASK_VARIABLES = frozenset({"error", "previous"})
DEFAULT_REASK = (
    "Your previous answer could not be parsed as a plan: {{ error }}\n"
    "Answer again with only the plan."
)


class ImageRef:
    """What a template sees for an image input: a label, never the bytes."""

    __slots__ = ("label", "index")

    def __init__(self, label: str, index: int) -> None:
        self.label = label
        self.index = index

    def __str__(self) -> str:  # pragma: no cover - finalize refuses to print it
        return f"<image {self.label}>"


class ImageAsText(Exception):
    """Internal: a template tried to print an image as text."""


def numbered(plan: Any, start: int = 1) -> str:
    """Jinja filter: one action per line, numbered (``1. locate('cyan block')``)."""
    steps = list(plan) if isinstance(plan, Plan) or isinstance(plan, (list, tuple)) else [plan]
    return "\n".join(f"{i}. {step}" for i, step in enumerate(steps, start=start))


def as_list(plan: Any) -> str:
    """Jinja filter: a plan in the Replan output format, ``[locate('cyan block'), done()]``."""
    from lera_flow.action_schemas.render import render_plan

    return render_plan(plan if isinstance(plan, Plan) else Plan.of(list(plan)))


def _finalize(value: Any) -> Any:
    if isinstance(value, ImageRef) or (
        isinstance(value, tuple) and value and all(isinstance(v, ImageRef) for v in value)
    ):
        raise ImageAsText(f"an image cannot be printed as text; use {{{{ {IMAGE_FUNCTION}(...) }}}}")
    if isinstance(value, (bytes, bytearray)):
        raise ImageAsText("raw bytes cannot be printed into a prompt")
    return value


ENVIRONMENT: BoundedSandbox = make_sandbox(_finalize, {"numbered": numbered, "as_list": as_list})
UNSUPPORTED_TAGS: dict[type, str] = {
    nodes.Include: "{% include %}",
    nodes.Import: "{% import %}",
    nodes.FromImport: "{% from ... import %}",
    nodes.Extends: "{% extends %}",
}
"""A stage is one self-contained template file: these would read other files."""


@dataclass(frozen=True)
class CompiledTemplate:
    """A checked, compiled stage template and the text it came from."""

    path: Path
    shown: str
    source: str
    template: jinja2.Template
    has_system: bool
    reask: jinja2.Template
    stamp: tuple[int, int]


_CACHE: dict[tuple[str, str], CompiledTemplate] = {}


def template_path(spec: StageSpec) -> Path:
    base = spec.source.parent if spec.source is not None else Path.cwd()
    return base / spec.template


def compiled(spec: StageSpec) -> CompiledTemplate:
    """The compiled template of ``spec`` (hot path: a dict lookup after the first call)."""
    hit = _CACHE.get((str(spec.source), spec.template))
    if hit is not None:
        return hit
    return compile_stage_template(spec)


def compile_stage_template(
    spec: StageSpec, *, reask_location: SourceLocation | None = None
) -> CompiledTemplate:
    """Read, compile and check the template of ``spec``; reuse the cache if the file is unchanged."""
    key = (str(spec.source), spec.template)
    path = template_path(spec)
    shown = display_path(path)
    try:
        stat = os.stat(path)
    except OSError:
        raise TemplateError(
            "template file not found", stage=spec.name, template=path.name, location=SourceLocation(shown)
        ) from None
    stamp = (stat.st_mtime_ns, stat.st_size)
    hit = _CACHE.get(key)
    if hit is not None and hit.stamp == stamp and hit.path == path:
        return hit
    from lera_flow.errors import ConfigError
    from lera_flow.yaml_source import read_config_text

    try:
        source = read_config_text(path)
    except ConfigError as exc:  # not UTF-8, too big, not a regular file
        raise TemplateError(exc.problem, stage=spec.name, template=path.name, location=exc.location) from None
    checker = _Checker(spec, shown, path.name)
    ast = checker.parse(source)
    checker.check(ast)
    template = checker.compile(ast, str(path))
    reask = _compile_reask(spec, reask_location)
    result = CompiledTemplate(
        path=path,
        shown=shown,
        source=source,
        template=template,
        has_system="system" in template.blocks,
        reask=reask,
        stamp=stamp,
    )
    _CACHE[key] = result
    return result


def _compile_reask(
    spec: StageSpec, location: SourceLocation | None
) -> jinja2.Template:
    text = spec.reask_template if spec.reask_template is not None else DEFAULT_REASK
    where = "reask_template"
    checker = _Checker(spec, str(location.path) if location else where, where, location=location)
    ast = checker.parse(text)
    checker.check_tags(ast)
    checker.check_filters(ast)
    checker.check_private_access(ast)
    unknown = sorted(meta.find_undeclared_variables(ast) - REASK_VARIABLES - set(ENVIRONMENT.globals))
    if unknown:
        raise TemplateError(
            f"reask_template uses variable {unknown[0]!r}; only 'error' and 'previous' exist there",
            stage=spec.name,
            template=where,
            variable=unknown[0],
            location=location,
            suggestion=closest(unknown[0], REASK_VARIABLES),
        )
    return checker.compile(ast, "<reask_template>")


def check_template_text(path: Path) -> None:
    """Check a template file that no stage spec names: syntax, blocks, tags, filters,
    private access (its variables cannot be checked without the spec's inputs)."""
    from lera_flow.errors import ConfigError
    from lera_flow.stages.stage_spec import StageSpec
    from lera_flow.yaml_source import read_config_text

    shown = display_path(path)
    alone = StageSpec(name=path.stem, inputs={}, output="text", template=path.name)
    checker = _Checker(alone, shown, path.name)
    try:
        source = read_config_text(path)
    except ConfigError as exc:
        raise TemplateError(exc.problem, stage=alone.name, template=path.name, location=exc.location) from None
    ast = checker.parse(source)
    checker.check_tags(ast)
    checker.check_filters(ast)
    checker.check_private_access(ast)
    checker.compile(ast, str(path))


class _Checker:
    """Static checks on a parsed template, each raising a located ``TemplateError``."""

    def __init__(
        self, spec: StageSpec, shown: str, name: str, *, location: SourceLocation | None = None
    ) -> None:
        self.spec = spec
        self.shown = shown
        self.name = name
        self.location = location
        """Where the text sits when it is not a file of its own (a spec's reask_template)."""

    def fail(self, problem: str, line: int | None, **kw: Any) -> TemplateError:
        where = self.location if self.location is not None else SourceLocation(self.shown, line)
        return TemplateError(problem, stage=self.spec.name, template=self.name, location=where, **kw)

    def parse(self, source: str) -> nodes.Template:
        try:
            return ENVIRONMENT.parse(source, filename=self.shown)
        except jinja2.TemplateSyntaxError as exc:
            raise self.fail(f"syntax error: {exc.message}", exc.lineno) from None

    def compile(self, ast: nodes.Template, filename: str) -> jinja2.Template:
        """Compile a checked AST with its loops guarded; generated code carries
        ``filename`` so render errors map to template lines."""
        try:
            code = ENVIRONMENT.compile(guard_loops(ast), filename=filename)
        except jinja2.TemplateAssertionError as exc:  # what the static checks above did not catch
            raise self.fail(exc.message or str(exc), exc.lineno) from None
        return ENVIRONMENT.template_class.from_code(ENVIRONMENT, code, ENVIRONMENT.make_globals(None), None)

    def check_filters(self, ast: nodes.Template) -> None:
        """Unknown filters and tests, found before Jinja's compiler trips over them."""
        for kind, known, noun in ((nodes.Filter, ENVIRONMENT.filters, "filter"),
                                  (nodes.Test, ENVIRONMENT.tests, "test")):
            for node in ast.find_all(kind):
                if node.name not in known:
                    raise self.fail(f"unknown {noun} {node.name!r}", node.lineno,
                                    suggestion=closest(node.name, known))

    def check_tags(self, ast: nodes.Template) -> None:
        for kind, tag in UNSUPPORTED_TAGS.items():
            for node in ast.find_all(kind):
                raise self.fail(f"{tag} is not supported: a stage template is one self-contained file",
                                node.lineno)

    def check(self, ast: nodes.Template) -> None:
        blocks = {b.name: b for b in ast.find_all(nodes.Block)}
        for name, block in blocks.items():
            if name not in BLOCKS:
                raise self.fail(
                    f"unknown block {name!r}", block.lineno,
                    suggestion=closest(name, BLOCKS),
                )
        if "user" not in blocks:
            raise self.fail("the template has no {% block user %}", 1)
        for node in ast.body:
            if isinstance(node, nodes.Output):
                for child in node.nodes:
                    if not (isinstance(child, nodes.TemplateData) and not child.data.strip()):
                        raise self.fail(
                            "text outside {% block system %} / {% block user %} is never sent",
                            child.lineno,
                        )
        self.check_tags(ast)
        self.check_filters(ast)
        self.check_private_access(ast)
        self._check_variables(ast)
        self._check_images(blocks)

    def _check_images_not_printed(self, user: nodes.Block, images: set[str]) -> None:
        """``{{ image }}`` (or a loop variable over ``images``, ``images[0]``...) printed as text
        is refused here, at load time, exactly as rendering would refuse it."""
        if not images:
            return
        bound = set(images)
        for node in user.find_all((nodes.For, nodes.Assign, nodes.Output)):
            if isinstance(node, nodes.For) and _image_valued(node.iter, bound):
                bound.update(_targets(node.target))
            elif isinstance(node, nodes.Assign) and _image_valued(node.node, bound):
                bound.update(_targets(node.target))
            elif isinstance(node, nodes.Output):
                for child in node.nodes:
                    if _image_valued(child, bound):
                        raise self.fail(
                            f"an image cannot be printed as text; use {{{{ {IMAGE_FUNCTION}(...) }}}}",
                            child.lineno,
                        )

    def check_private_access(self, ast: nodes.Template) -> None:
        for node in ast.find_all((nodes.Getattr, nodes.Getitem, nodes.Filter)):
            name: Any = None
            if isinstance(node, nodes.Getattr):
                name = node.attr
            elif isinstance(node, nodes.Getitem) and isinstance(node.arg, nodes.Const):
                name = node.arg.value
            elif isinstance(node, nodes.Filter) and node.name == "attr" and node.args:
                arg = node.args[0]
                name = arg.value if isinstance(arg, nodes.Const) else None
            if isinstance(name, str) and name.startswith("_"):
                raise self.fail(
                    f"access to the private attribute {name!r} is blocked by the sandbox",
                    node.lineno,
                )

    def _check_variables(self, ast: nodes.Template) -> None:
        known = set(self.spec.inputs) | {IMAGE_FUNCTION} | set(ENVIRONMENT.globals)
        unknown = meta.find_undeclared_variables(ast) - known
        if not unknown:
            return
        lines = {n.name: n.lineno for n in _names(ast) if n.name in unknown}
        name = min(unknown, key=lambda n: (lines.get(n, 0), n))
        raise self.fail(
            f"the template uses variable {name!r}, which is not an input of the stage "
            f"(inputs: {', '.join(self.spec.inputs) or 'none'})",
            lines.get(name),
            variable=name,
            suggestion=closest(name, self.spec.inputs),
        )

    def _check_images(self, blocks: dict[str, nodes.Block]) -> None:
        images = [n for n, i in self.spec.inputs.items() if i.kind in ("image", "images")]
        system = blocks.get("system")
        if system is not None:
            for node in _names(system):
                if node.name == IMAGE_FUNCTION or node.name in images:
                    raise self.fail(
                        "images may only be placed in the user message, not in the system block",
                        node.lineno,
                    )
        self._check_images_not_printed(blocks["user"], set(images))
        user_names = {n.name for n in _names(blocks["user"])}
        for name in images:
            if name not in user_names or IMAGE_FUNCTION not in user_names:
                raise self.fail(
                    f"image input {name!r} is never placed; add {{{{ {IMAGE_FUNCTION}({name}) }}}} "
                    "to the user block",
                    blocks["user"].lineno,
                    variable=name,
                )


_PICKS = frozenset({"first", "last", "random"})
"""Filters that take one item of a list: ``images | first`` is still an image."""


def _image_valued(expr: nodes.Node, images: set[str]) -> bool:
    """Whether ``expr`` evaluates to an image input (or a tuple of them): what ``_finalize``
    refuses to print at render time."""
    if isinstance(expr, nodes.Name):
        return expr.name in images
    if isinstance(expr, nodes.Getitem):
        return _image_valued(expr.node, images)
    if isinstance(expr, nodes.Filter):
        return expr.name in _PICKS and expr.node is not None and _image_valued(expr.node, images)
    if isinstance(expr, nodes.CondExpr):
        return _image_valued(expr.expr1, images) or (expr.expr2 is not None and _image_valued(expr.expr2, images))
    return False


def _targets(target: nodes.Node) -> list[str]:
    """The names a ``{% for %}`` or ``{% set %}`` binds."""
    return [n.name for n in target.find_all(nodes.Name)] + ([target.name] if isinstance(target, nodes.Name) else [])


def _names(node: nodes.Node) -> Iterator[nodes.Name]:
    for found in node.find_all(nodes.Name):
        if found.ctx == "load":
            yield found
