"""The Python API for robot integrators: one call from a failed plan to a new plan.

``replan(instruction=..., image=..., plan=..., failed_action=..., model=...)``
loads the pipeline, builds a router (or uses the one given), runs the
pipeline once and returns the new ``Plan``; it raises ``PlanError``, ``NoAnswer`` or a
``ProviderError`` instead of returning a failure. ``replan_result`` returns
the whole ``ReplanResult`` (stage records included) and never raises those.
"""

from __future__ import annotations

import os
import re
from typing import Any, Mapping, Sequence, Union

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.defaults import DEFAULT_MODEL, DEFAULT_PIPELINE
from lera_flow.errors import PlanError, UsageError
from lera_flow.messages import Image, ReferenceHints
from lera_flow.pipeline.pipeline_spec import Pipeline
from lera_flow.pipeline.result import ReplanInputs, ReplanResult

ImageLike = Union[Image, bytes, str, os.PathLike]
PlanLike = Union[Plan, str, Sequence[Action]]
_QUOTED = re.compile(r"'((?:[^'\\]|\\.)*)'|\"((?:[^\"\\]|\\.)*)\"")


def as_image(value: ImageLike | None) -> Image | None:
    """An ``Image`` from an Image, PNG/JPEG bytes or a file path (decoded and verified)."""
    from lera_flow.images import decode_image, read_image_file

    if value is None or isinstance(value, Image):
        return value
    if isinstance(value, (bytes, bytearray)):
        return decode_image(bytes(value), source="the image bytes")
    return read_image_file(os.fspath(value))


def split_actions(text: str) -> list[str]:
    """Split plan text like ``a('x'), b('y, z')`` into action texts at top-level commas and
    line breaks (outside quotes and brackets), e.g. to pick the failed action by index."""
    text = text.strip()
    if text.startswith("[") and text.endswith("]"):
        text = text[1:-1]
    out, depth, quote, current = [], 0, "", []
    for ch in text:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch in ",\n" and depth == 0:
            out.append("".join(current))
            current = []
            continue
        current.append(ch)
    out.append("".join(current))
    return [a for a in (x.strip() for x in out) if a]


def objects_in(text: str) -> tuple[str, ...]:
    """Quoted names in a plan text, in order of appearance, without duplicates."""
    seen: dict[str, None] = {}
    for match in _QUOTED.finditer(text):
        seen.setdefault(match.group(1) if match.group(1) is not None else match.group(2), None)
    return tuple(seen)


def as_plan(value: PlanLike | None, schema: Any, objects: Sequence[str], what: str = "plan") -> Plan:
    """A ``Plan`` from a Plan, actions or text; unparseable text is the caller's ``UsageError``."""
    if value is None:
        return Plan()
    if isinstance(value, Plan):
        return value
    if isinstance(value, str):
        if not value.strip():
            return Plan()
        from lera_flow.action_schemas.parser import parse_plan

        try:
            return parse_plan(value, schema, objects, require_end=False)
        except PlanError as exc:
            raise UsageError(f"the {what} given is not a plan: {exc}") from None
    return Plan.of(list(value))


def as_hints(value: ReferenceHints | Mapping[str, Any], where: str = "hints") -> ReferenceHints:
    """``ReferenceHints`` from hints or a mapping with ``plan`` (a list of action texts, or plan
    text as a hints file writes it), optional ``facts`` and ``failure``; a bad one is a ``UsageError``."""
    if isinstance(value, ReferenceHints):
        return value
    if not isinstance(value, Mapping) or "plan" not in value:
        raise UsageError(f"{where}: expected a mapping with 'plan' (and optional 'facts', 'failure')")
    data = dict(value)
    if isinstance(data["plan"], str):
        data["plan"] = split_actions(data["plan"])
    try:
        return ReferenceHints.model_validate(data)
    except ValueError as exc:  # pydantic's ValidationError, told as a usage error
        raise UsageError(f"{where}: {exc}") from None


def replan_inputs(
    *,
    instruction: str,
    plan: PlanLike,
    image: ImageLike | None = None,
    images: Sequence[ImageLike] = (),
    executed: PlanLike | None = None,
    failed_action: Action | str | None = None,
    objects: Sequence[str] | None = None,
    schema: Any,
    hints: ReferenceHints | Mapping[str, Any] | None = None,
) -> ReplanInputs:
    """``ReplanInputs`` from loose arguments.

    ``plan`` is the current plan (the whole plan, or only what was left when
    the action failed). ``failed_action`` defaults to the first action after
    ``executed``; ``executed`` defaults to the actions of ``plan`` before it.
    ``objects`` defaults to the names quoted in the plans and in the hints' plan.
    ``images`` is a short history of frames (``input.images``), oldest first.
    """
    if objects is None:
        names: list[str] = []
        for part in (plan, executed, failed_action):
            if isinstance(part, str):
                names += objects_in(part)
            elif isinstance(part, Action):
                names += part.args
            elif part is not None:
                names += [a for action in part for a in action.args]
        if hints is not None:
            plan_of_hints = hints.plan if isinstance(hints, ReferenceHints) else hints.get("plan", ())
            names += [n for action in plan_of_hints for n in objects_in(str(action))]
        objects = tuple(dict.fromkeys(names))
    objects = tuple(objects)
    whole = as_plan(plan, schema, objects)
    done = as_plan(executed, schema, objects, "executed actions") if executed is not None else None
    start = len(done) if done is not None and whole.actions[: len(done)] == done.actions else 0
    failed: Action | None
    if failed_action is None:
        if start >= len(whole):
            raise UsageError("no failed action: the plan has no action after the executed ones")
        index, failed = start, whole[start]
    else:
        if isinstance(failed_action, Action):
            failed = failed_action
        else:
            failed = as_plan(failed_action, schema, objects, "failed action")[0]
        found = [i for i in range(start, len(whole)) if whole[i] == failed]
        if not found:
            raise UsageError(f"the failed action {failed} is not in the plan after the executed actions")
        index = found[0]
    if done is None:
        done = Plan.of(whole.actions[:index])
    if hints is not None:
        hints = as_hints(hints)  # the reference provider answers with it: refuse it here, not as its answer
        as_plan("\n".join(hints.plan), schema, objects, "hints' plan")
    from lera_flow.messages import PrivilegedContext

    return ReplanInputs(
        instruction=instruction,
        image=as_image(image),
        images=tuple(as_image(i) for i in images),
        executed_actions=done,
        failed_action=failed,
        remaining_plan=Plan.of(whole.actions[index:]),
        plan=whole,
        objects=objects,
        privileged=PrivilegedContext.of(hints) if hints is not None else None,
    )


def replan_result(
    *,
    instruction: str,
    plan: PlanLike,
    image: ImageLike | None = None,
    images: Sequence[ImageLike] = (),
    executed: PlanLike | None = None,
    failed_action: Action | str | None = None,
    pipeline: str | Pipeline = DEFAULT_PIPELINE,
    model: str = DEFAULT_MODEL,
    objects: Sequence[str] | None = None,
    api_base: str | None = None,
    api_key: str | None = None,
    cache_mode: str | None = None,
    cache_dir: str | None = None,
    action_schema: str | None = None,
    search_path: Sequence[str] = (),
    overrides: Sequence[str] = (),
    hints: ReferenceHints | Mapping[str, Any] | None = None,
    timeout_s: float | None = None,
    retries: int | None = None,
    router: Any = None,
    raise_errors: bool = False,
) -> ReplanResult:
    """Like ``replan`` but returns the whole ``ReplanResult`` (stage records included).

    ``pipeline`` may also be a ``Pipeline`` loaded already (``load_pipeline``), which a
    caller that replans often (the service) loads once; ``search_path``, ``overrides``
    and ``action_schema`` are then not used."""
    from lera_flow.pipeline.loader import load_pipeline
    from lera_flow.pipeline.runner import run_pipeline
    from lera_flow.router.build import build_router

    if isinstance(pipeline, Pipeline):
        loaded = pipeline
    else:
        loaded = load_pipeline(pipeline, search_path=tuple(str(p) for p in search_path), overrides=tuple(overrides),
                               default_model=model, action_schema=action_schema)
    inputs = replan_inputs(
        instruction=instruction,
        plan=plan,
        image=image,
        images=images,
        executed=executed,
        failed_action=failed_action,
        objects=objects,
        schema=loaded.action_schema,
        hints=hints,
    )
    if loaded.uses_image and inputs.image is None and not inputs.images:
        raise UsageError(
            f"pipeline {loaded.name!r} looks at the camera image: give image=... (CLI: --image FILE)"
        )
    own_router = router is None
    if own_router:
        given = {"api_base": api_base, "api_key": api_key, "cache_mode": cache_mode, "cache_dir": cache_dir,
                 "timeout_s": timeout_s, "retries": retries}
        router = build_router(**{k: v for k, v in given.items() if v is not None})  # the rest: the defaults
    try:
        return run_pipeline(loaded, inputs, router, raise_errors=raise_errors)
    finally:
        if own_router and router.cache is not None:
            router.cache.close()


def replan(
    *,
    instruction: str,
    plan: PlanLike,
    image: ImageLike | None = None,
    images: Sequence[ImageLike] = (),
    executed: PlanLike | None = None,
    failed_action: Action | str | None = None,
    pipeline: str | Pipeline = DEFAULT_PIPELINE,
    model: str = DEFAULT_MODEL,
    objects: Sequence[str] | None = None,
    api_base: str | None = None,
    api_key: str | None = None,
    cache_mode: str | None = None,
    cache_dir: str | None = None,
    action_schema: str | None = None,
    search_path: Sequence[str] = (),
    overrides: Sequence[str] = (),
    hints: ReferenceHints | Mapping[str, Any] | None = None,
    timeout_s: float | None = None,
    retries: int | None = None,
    router: Any = None,
) -> Plan:
    """A new plan after ``failed_action`` failed; raises ``PlanError``/``NoAnswer``/``ProviderError``.

    ``image`` is an ``Image``, PNG/JPEG bytes or a file path; ``plan`` a
    ``Plan``, a sequence of ``Action``s or text like ``"locate('cyan block'),
    pick('cyan block')"``. ``objects`` is the parser's vocabulary (default: the
    names quoted in the plan). ``model``, ``cache_mode`` (``$LERA_FLOW_CACHE`` or ``record``),
    ``cache_dir``, ``timeout_s`` and ``retries`` default as on the command line
    (``lera_flow.defaults``, ``RouterSettings``). ``model="reference"`` (the default) needs
    ``hints`` (privileged state): pass a real model string such as ``"openai/gpt-4o"``.
    """
    result = replan_result(
        instruction=instruction,
        plan=plan,
        image=image,
        images=images,
        executed=executed,
        failed_action=failed_action,
        pipeline=pipeline,
        model=model,
        objects=objects,
        api_base=api_base,
        api_key=api_key,
        cache_mode=cache_mode,
        cache_dir=cache_dir,
        action_schema=action_schema,
        search_path=search_path,
        overrides=overrides,
        hints=hints,
        timeout_s=timeout_s,
        retries=retries,
        router=router,
        raise_errors=True,
    )
    assert result.plan is not None  # raise_errors=True: failures raised above
    return result.plan
