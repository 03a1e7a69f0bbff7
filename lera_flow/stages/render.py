"""Render a stage spec's template with typed variables into chat messages.

``render_stage`` checks each variable against the spec's input kinds, renders
the ``system`` and ``user`` blocks in the sandbox and splits the user text at
``{{ image_part(x) }}`` markers into ``ImagePart``s (a random per-render token,
so input text cannot forge one). ``render_reask`` builds the follow-up message
after a plan failed to parse; ``template_hash`` keys the response cache.
"""

from __future__ import annotations

import hashlib
import json
import re
import secrets
from types import TracebackType
from typing import Any, Mapping

import jinja2
from jinja2.exceptions import SecurityError, UndefinedError

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.errors import SourceLocation, TemplateError
from lera_flow.lookup import closest
from lera_flow.messages import ChatMessage, ContentPart, Image, ImagePart, TextPart
from lera_flow.stages.sandbox import GUARD_NAME, LoopGuard, RenderLimitExceeded, collect
from lera_flow.stages.stage_spec import StageSpec
from lera_flow.stages.templates import (
    IMAGE_FUNCTION,
    CompiledTemplate,
    ImageAsText,
    ImageRef,
    compiled,
)

_UNDEFINED_NAME = re.compile(r"'([^']+)' is undefined")
_KIND_NAMES = {
    "text": "text (str)",
    "plan": "a plan (Plan)",
    "action": "an action (Action)",
    "image": "an image (Image)",
    "images": "a tuple of images (tuple[Image, ...])",
}


def render_stage(
    spec: StageSpec, variables: Mapping[str, Any], *, stage_id: str | None = None
) -> tuple[ChatMessage, ...]:
    """The messages ``spec`` sends for ``variables`` (slot name -> value).

    Values by input kind: text -> ``str`` (a ``Plan`` or ``Action`` is turned
    into its text), plan -> ``Plan``, action -> ``Action``, image -> ``Image``,
    images -> sequence of ``Image``. An optional slot may be left out or given
    as None; the template sees it as undefined (test with ``is defined``).
    """
    stage = stage_id or spec.name
    tpl = compiled(spec)
    context, images = _context(spec, variables, stage, tpl)
    marker = f"\x00{secrets.token_hex(8)}\x00"
    placed: set[int] = set()

    def image_part(value: Any) -> str:
        refs = value if isinstance(value, tuple) else (value,)
        out = []
        for ref in refs:
            if not isinstance(ref, ImageRef):
                raise ImageAsText(f"{IMAGE_FUNCTION}() takes an image input, got {type(ref).__name__}")
            placed.add(ref.index)
            out.append(f"{marker}{ref.index}{marker}")
        return "".join(out)

    context[IMAGE_FUNCTION] = image_part
    guard = context[GUARD_NAME] = LoopGuard()
    try:
        ctx = tpl.template.new_context(context)
        system = collect(tpl.template.blocks["system"](ctx), guard).strip() if tpl.has_system else ""
        user = collect(tpl.template.blocks["user"](ctx), guard).strip()
    except Exception as exc:  # noqa: BLE001 - every template failure becomes a TemplateError
        raise _template_error(exc, stage, tpl) from None
    if len(placed) != len(images):
        raise TemplateError(
            "an image input was given but the template did not place it; "
            f"every image must go through {{{{ {IMAGE_FUNCTION}(...) }}}}",
            stage=stage, template=tpl.shown,
        )
    messages: list[ChatMessage] = []
    if system:
        if marker in system:  # the static check forbids this; keep images out regardless
            raise TemplateError("images may only be placed in the user message", stage=stage, template=tpl.shown)
        messages.append(ChatMessage.model_construct(role="system", content=(TextPart.model_construct(text=system),)))
    # model_construct: the parts are built here from checked values (hot path, no re-validation)
    messages.append(ChatMessage.model_construct(role="user", content=_split(user, marker, images)))
    return tuple(messages)


def render_reask(spec: StageSpec, error: str, previous: str) -> ChatMessage:
    """The user message sent after the answer ``previous`` failed to parse with ``error``."""
    tpl = compiled(spec)
    guard = LoopGuard()
    try:
        ctx = tpl.reask.new_context({"error": error, "previous": previous, GUARD_NAME: guard})
        text = collect(tpl.reask.root_render_func(ctx), guard).strip()
    except Exception as exc:  # noqa: BLE001
        raise TemplateError(f"reask_template failed: {exc}", stage=spec.name, template=tpl.shown) from None
    return ChatMessage.of_text("user", text)


def template_hash(spec: StageSpec) -> str:
    """sha256 over the spec's canonical JSON and its template source text. The output
    cap, the reading (``parse``) and ``reask_on`` are left out: they shape what is made
    of an answer, not the request."""
    tpl = compiled(spec)
    canonical = json.dumps(
        spec.model_dump(mode="json", exclude={"max_output_chars", "parse", "reask_on"}),
        sort_keys=True, separators=(",", ":"), ensure_ascii=False,
    )
    digest = hashlib.sha256(canonical.encode("utf-8"))
    digest.update(b"\x00")
    digest.update(tpl.source.encode("utf-8"))
    return digest.hexdigest()


def _split(text: str, marker: str, images: list[Image]) -> tuple[ContentPart, ...]:
    pieces = text.split(marker)
    parts: list[ContentPart] = []
    for position, piece in enumerate(pieces):
        if position % 2:
            parts.append(ImagePart.model_construct(image=images[int(piece)]))
        elif piece:
            parts.append(TextPart.model_construct(text=piece))
    return tuple(parts)


def _context(
    spec: StageSpec, variables: Mapping[str, Any], stage: str, tpl: CompiledTemplate
) -> tuple[dict[str, Any], list[Image]]:
    context: dict[str, Any] = {}
    images: list[Image] = []
    for name, value in variables.items():
        slot = spec.inputs.get(name)
        if slot is None:
            raise TemplateError(
                f"variable {name!r} is not an input of the stage (inputs: {', '.join(spec.inputs)})",
                stage=stage, template=tpl.shown, variable=name,
                suggestion=closest(name, spec.inputs),
            )
        if value is None:
            continue
        converted = _convert(slot.kind, value, images)
        if converted is None:
            raise TemplateError(
                f"variable {name!r} should be {_KIND_NAMES[slot.kind]}, got {type(value).__name__}",
                stage=stage, template=tpl.shown, variable=name,
            )
        context[name] = converted
    for name, slot in spec.inputs.items():
        if slot.required and name not in context:
            raise TemplateError(
                f"required input {name!r} ({slot.kind}) was not given",
                stage=stage, template=tpl.shown, variable=name,
            )
    return context, images


def _convert(kind: str, value: Any, images: list[Image]) -> Any:
    """The template-side value for an input of ``kind``, or None if ``value`` does not fit."""
    if kind == "text":
        return str(value) if isinstance(value, (str, Plan, Action)) else None
    if kind == "plan":
        return value if isinstance(value, Plan) else None
    if kind == "action":
        return value if isinstance(value, Action) else None
    if kind == "image":
        return _image_ref(value, images) if isinstance(value, Image) else None
    if isinstance(value, (list, tuple)) and all(isinstance(v, Image) for v in value):
        return tuple(_image_ref(v, images) for v in value)
    return None


def _image_ref(image: Image, images: list[Image]) -> ImageRef:
    images.append(image)
    return ImageRef(image.label, len(images) - 1)


def _template_error(exc: BaseException, stage: str, tpl: CompiledTemplate) -> TemplateError:
    line = _template_line(exc.__traceback__, tpl)
    location = SourceLocation(tpl.shown, line)
    if isinstance(exc, UndefinedError):
        match = _UNDEFINED_NAME.search(str(exc))
        variable = match.group(1) if match else None
        problem = f"undefined variable {variable!r}" if variable else f"undefined value: {exc}"
        return TemplateError(problem, stage=stage, template=tpl.path.name, variable=variable, location=location)
    if isinstance(exc, SecurityError):
        return TemplateError(f"blocked by the sandbox: {exc}", stage=stage, template=tpl.path.name, location=location)
    if isinstance(exc, RenderLimitExceeded):
        return TemplateError(f"render stopped: {exc}", stage=stage, template=tpl.path.name, location=location)
    if isinstance(exc, ImageAsText):
        return TemplateError(str(exc), stage=stage, template=tpl.path.name, location=location)
    if isinstance(exc, jinja2.TemplateError):
        return TemplateError(f"render failed: {exc}", stage=stage, template=tpl.path.name, location=location)
    return TemplateError(
        f"render failed: {type(exc).__name__}: {exc}", stage=stage, template=tpl.path.name, location=location
    )


def _template_line(tb: TracebackType | None, tpl: CompiledTemplate) -> int | None:
    """The template line of the innermost traceback frame in the template's code."""
    filename = str(tpl.path)
    line = None
    while tb is not None:
        if tb.tb_frame.f_code.co_filename == filename:
            line = tpl.template.get_corresponding_lineno(tb.tb_lineno)
        tb = tb.tb_next
    return line
