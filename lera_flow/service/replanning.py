"""One replan request from wire to answer: validate it, decode its images, run the pipeline.

``Replanner.run(payload)`` is the blocking part of ``POST /v1/replan`` (a
worker thread runs it): the JSON body or the multipart fields become a
``ReplanRequest``, images are decoded and verified, the model is checked
against what the server allows, and ``lera_flow.pipeline.api.replan_result``
runs with the server's shared router, exactly as an in-process call would.
"""

from __future__ import annotations

import base64
import binascii
import fnmatch
import json
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

from pydantic import ValidationError

from lera_flow.errors import ImageError, LeraFlowError, ProviderError, UsageError, error_from_name
from lera_flow.lookup import not_found
from lera_flow.messages import Image
from lera_flow.pipeline.result import ReplanResult, StageRecord
from lera_flow.router.model_ref import model_ref
from lera_flow.service.catalog import Catalog
from lera_flow.service.models import ReplanRequest, ReplanResponse, Usage
from lera_flow.service.settings import ServiceSettings

SERVER_SIDE = frozenset({"api_base", "api-base", "api_key", "api-key", "key", "base_url", "headers"})
"""Fields a request may not set: where and how the model is called is the server's business."""
_DATA_URL = "base64,"


@dataclass(frozen=True)
class Payload:
    """A request body as it came off the wire: JSON bytes, or multipart fields and files."""

    json: bytes | None = None
    fields: dict[str, list[str]] = field(default_factory=dict)
    files: dict[str, list[bytes]] = field(default_factory=dict)


@dataclass(frozen=True)
class Failure:
    """No new plan: the error (a library exception) and the stages run before it."""

    error: LeraFlowError
    stages: tuple[StageRecord, ...] = ()


class _RequestRouter:
    """The shared router as one request sees it: remembers the provider error that ended it
    (a ``ReplanResult`` keeps only its message), so the error body names the right class."""

    def __init__(self, router: Any) -> None:
        self._router = router
        self.error: ProviderError | None = None

    @property
    def settings(self) -> Any:
        return self._router.settings

    @property
    def cache(self) -> Any:
        return self._router.cache

    def complete(self, request: Any) -> Any:
        try:
            return self._router.complete(request)
        except ProviderError as exc:
            self.error = exc
            raise


def invalid_request(exc: ValidationError) -> UsageError:
    """The first problem of a request body, in one line that says what to change."""
    errors = exc.errors(include_url=False)
    error = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])  # a misspelt name first
    # union members show up in the location as 'constrained-str', 'list[str]': leave them out
    where = ".".join(str(p) for p in error["loc"] if isinstance(p, int) or str(p).isidentifier()) or "the body"
    if error["type"] == "json_invalid":
        return UsageError(f"the request body is not valid JSON: {error['msg']}")
    if error["type"] == "extra_forbidden":
        key = str(error["loc"][-1])
        if key in SERVER_SIDE:
            return UsageError(f"request field {key!r}: a request chooses the pipeline and the model, never the "
                              "API base or a key (those are the server's own)")
        return not_found("field", key, ReplanRequest.model_fields, problem=f"request field {key!r} is unknown")
    message = str(error["msg"])
    return UsageError(f"request field {where}: {message[:1].lower() + message[1:]}")


def request_from_form(fields: dict[str, list[str]], files: dict[str, list[bytes]]) -> tuple[ReplanRequest, list[bytes]]:
    """A multipart form as a ``ReplanRequest`` plus the uploaded image bytes."""
    data: dict[str, Any] = {}
    for key, values in fields.items():
        if key == "objects":
            data[key] = [name.strip() for value in values for name in value.split(",") if name.strip()]
        elif key == "images":
            data[key] = list(values)  # base64 text parts
        elif len(values) > 1:
            raise UsageError(f"form field {key!r} is given {len(values)} times; give it once")
        else:
            data[key] = values[0]
    hint_files = files.get("hints", [])
    if hint_files:
        data["hints"] = hint_files[-1].decode("utf-8", errors="replace")
    if isinstance(data.get("hints"), str):
        try:
            data["hints"] = json.loads(data["hints"])
        except ValueError as exc:
            raise UsageError(f"form field 'hints' is not JSON: {exc}") from None
    failed = data.get("failed_action")
    if isinstance(failed, str) and failed.strip().isdigit():
        data["failed_action"] = int(failed)
    unknown_files = sorted(set(files) - {"images", "hints"})
    if unknown_files:
        raise UsageError(f"upload field {unknown_files[0]!r} is unknown; send camera frames as 'images'")
    try:
        request = ReplanRequest.model_validate(data)
    except ValidationError as exc:
        raise invalid_request(exc) from None
    return request, list(files.get("images", []))


def base64_images(texts: Sequence[str]) -> list[bytes]:
    out = []
    for index, text in enumerate(texts):
        body = text.split(_DATA_URL, 1)[1] if text.startswith("data:") and _DATA_URL in text else text
        try:
            out.append(base64.b64decode("".join(body.split()), validate=True))
        except (binascii.Error, ValueError) as exc:
            raise ImageError(f"images[{index}] is not base64 ({exc})") from None
    return out


def _joined(value: str | list[str] | None) -> str | None:
    return ", ".join(value) if isinstance(value, list) else value


class Replanner:
    """Runs replans for the service with one shared router (thread-safe)."""

    def __init__(self, settings: ServiceSettings, router: Any, catalog: Catalog) -> None:
        self.settings = settings
        self.router = router
        self.catalog = catalog

    def parse(self, payload: Payload) -> tuple[ReplanRequest, list[bytes]]:
        if payload.json is not None:
            try:
                request = ReplanRequest.model_validate_json(payload.json)
            except ValidationError as exc:
                raise invalid_request(exc) from None
            return request, []
        return request_from_form(payload.fields, payload.files)

    def images(self, request: ReplanRequest, uploads: list[bytes]) -> list[Image]:
        from lera_flow.images import decode_image

        raw = base64_images(request.images) + uploads
        if len(raw) > self.settings.max_images:
            raise ImageError(f"{len(raw)} images in one request; this server takes at most {self.settings.max_images}")
        return [decode_image(data, source=f"images[{i}]", max_pixels=self.settings.max_image_pixels)
                for i, data in enumerate(raw)]

    def model(self, request: ReplanRequest) -> str:
        model = request.model or self.settings.default_model
        if model_ref(model).reads_a_file:
            raise UsageError(f"model {model!r} reads a file on the server; a request may not choose it")
        allowed = self.settings.allow_models or (self.settings.default_model,)  # default: the server's own
        if not any(fnmatch.fnmatchcase(model, pattern) for pattern in allowed):
            raise UsageError(f"model {model!r} is not served here (allowed: {', '.join(allowed)})")
        return model

    def run(self, payload: Payload, *, request_id: str, trace: dict[str, Any]) -> ReplanResponse | Failure:
        from lera_flow.pipeline.api import split_actions
        from lera_flow.pipeline.api import replan_result

        started = time.perf_counter()
        request, uploads = self.parse(payload)
        pipeline = request.pipeline or self.settings.default_pipeline
        trace.update(pipeline=pipeline, model=request.model or self.settings.default_model)
        model = self.model(request)
        loaded = self.catalog.pipeline(pipeline, model)  # a name the server lists, loaded once
        images = self.images(request, uploads)
        trace["images"] = [{"sha256": image.sha256, "bytes": len(image.png)} for image in images]
        plan = _joined(request.plan) or ""
        failed: str | None
        if isinstance(request.failed_action, int):
            actions = split_actions(plan)
            if not 1 <= request.failed_action <= len(actions):
                raise UsageError(f"failed_action {request.failed_action}: the plan has {len(actions)} actions "
                                 "(the index is 1-based)")
            failed = actions[request.failed_action - 1]
        else:
            failed = request.failed_action
        trace.update(instruction=request.instruction, failed_action=failed)
        router = _RequestRouter(self.router)
        result = replan_result(
            instruction=request.instruction,
            plan=plan,
            image=images[-1] if images else None,
            images=images,
            executed=_joined(request.executed),
            failed_action=failed,
            pipeline=loaded,
            model=model,
            objects=request.objects,
            hints=request.hints.to_hints() if request.hints is not None else None,
            router=router,
        )
        trace.update(stages=len(result.stages), cache_hit=_all_hits(result.stages), cost_usd=_cost(result.stages))
        if result.plan is None:
            failure = result.failure
            error = router.error or error_from_name(
                _error_name(failure.kind if failure is not None else "invalid_plan"),
                failure.message if failure is not None else "no plan came back",
                {"outcome": failure.kind} if failure is not None and failure.error == "NoAnswer" else None,
            )
            trace["error"] = type(error).__name__
            return Failure(error=error, stages=result.stages)
        return self.response(result, request_id=request_id, model=model, latency_s=time.perf_counter() - started,
                             trace=trace)

    @staticmethod
    def response(result: ReplanResult, *, request_id: str, model: str, latency_s: float,
                 trace: dict[str, Any]) -> ReplanResponse:
        from lera_flow.action_schemas.render import render_plan

        assert result.plan is not None
        stages = result.stages
        text = render_plan(result.plan)
        usage = Usage(
            prompt_tokens=_total(s.prompt_tokens for s in stages),
            completion_tokens=_total(s.completion_tokens for s in stages),
            calls=sum(s.attempts for s in stages),
            cache_hits=sum(1 for s in stages if s.cache_hit),
        )
        trace.update(new_plan=text, prompt_tokens=usage.prompt_tokens, completion_tokens=usage.completion_tokens)
        return ReplanResponse(
            request_id=request_id, pipeline=result.pipeline, model=model, plan=text,
            actions=list(result.plan.actions), stages=list(stages), usage=usage, cost=_cost(stages),
            cache_hit=_all_hits(stages), latency_s=round(latency_s, 6),
        )


def _total(values: Any) -> int | None:
    items = list(values)
    return None if not items or any(v is None for v in items) else sum(items)


def _cost(stages: Sequence[StageRecord]) -> float | None:
    costs = [s.cost_usd for s in stages]
    return None if not costs or any(c is None for c in costs) else float(sum(costs))  # type: ignore[arg-type]


def _all_hits(stages: Sequence[StageRecord]) -> bool:
    return bool(stages) and all(s.cache_hit for s in stages)


def _error_name(kind: str) -> str:
    """The exception class a replan failure of ``kind`` is raised as."""
    if kind == "invalid_plan":
        return "PlanError"
    return "NoAnswer" if kind in ("refusal", "blocked", "empty") else "ProviderError"
