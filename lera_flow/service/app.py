"""The FastAPI app of ``lera-flow serve``: routes, auth, error bodies and middleware wired together.

``create_app(settings)`` builds one router (and response cache) shared by every
request, a worker pool as large as the limit of calls in flight, and the
routes ``POST /v1/replan``, ``GET /v1/pipelines``, ``GET /v1/health`` (no
token needed) and the OpenAPI page at ``/docs``. The work of a replan is
``lera_flow.service.replanning``; admission, traces and shutdown are their own
modules. Requires the ``[serve]`` extra.
"""

from __future__ import annotations

import asyncio
import logging
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from contextlib import asynccontextmanager
from typing import Any, AsyncIterator

from fastapi import FastAPI, Request
from fastapi.openapi.utils import get_openapi
from fastapi.responses import Response
from starlette.datastructures import UploadFile
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.requests import ClientDisconnect

from lera_flow import __version__
from lera_flow.errors import RequestTimeout, ServiceUnavailable, UsageError
from lera_flow.http_common.admission import DRAIN_RETRY_AFTER_S, BodyLimit, Gate
from lera_flow.http_common.auth import BearerCheck
from lera_flow.http_common.error_body import ErrorBody
from lera_flow.service.catalog import Catalog
from lera_flow.service.models import (
    Health,
    HintsBody,
    PipelinesResponse,
    ReplanForm,
    ReplanRequest,
    ReplanResponse,
)
from lera_flow.http_common.responses import error_response, install_error_handlers, token_dependency
from lera_flow.http_common.shutdown import DrainMiddleware
from lera_flow.service.replanning import Failure, Payload, Replanner
from lera_flow.service.settings import ServiceSettings
from lera_flow.service.traces import TraceLog, TraceMiddleware

log = logging.getLogger("lera_flow.service")
ERROR_STATUSES = (401, 402, 404, 408, 409, 413, 415, 422, 429, 500, 502, 503, 504)
DESCRIPTION = (
    "LERa replanning for robots: send the failed action, the plan and the camera frame(s); "
    "get the new plan, each stage's output, usage, cost and whether the cache answered. "
    "Errors carry the library's exception class name in `error.type`."
)


async def read_payload(request: Request, max_files: int) -> Payload:
    """The body as JSON bytes, or as multipart fields and uploaded files."""
    content_type = request.headers.get("content-type", "").lower()
    if content_type.startswith("multipart/form-data"):
        try:
            form = await request.form(max_files=max_files, max_fields=200)
        except StarletteHTTPException as exc:
            raise UsageError(f"the multipart body is malformed: {exc.detail}") from None
        fields: dict[str, list[str]] = {}
        files: dict[str, list[bytes]] = {}
        for key, value in form.multi_items():
            if isinstance(value, UploadFile):
                files.setdefault(key, []).append(await value.read())
            else:
                fields.setdefault(key, []).append(value)
        await form.close()
        return Payload(fields=fields, files=files)
    if content_type and not content_type.startswith("application/json"):
        error = UsageError(f"content type {content_type.split(';')[0]!r}: send application/json "
                           "(curl: -H 'Content-Type: application/json') or multipart/form-data (curl -F)")
        error.http_status = 415  # type: ignore[attr-defined]
        raise error
    return Payload(json=await request.body())


def body_timeout(seconds: float) -> UsageError:
    """408 for a body that did not arrive in time (a slow or stalled upload)."""
    error = UsageError(f"the request body did not arrive within {seconds:g} s; send it whole and at once")
    error.http_status = 408  # type: ignore[attr-defined]
    return error


def _warm_up(model: str) -> None:
    """Import and warm litellm in the background when the default model needs it (it takes
    seconds), as the run engine's workers do, so the first robot does not wait for it."""
    from lera_flow.router.litellm_provider import warm_litellm
    from lera_flow.router.model_ref import model_ref

    if model_ref(model).served_by_litellm:
        threading.Thread(target=warm_litellm, name="lera-flow-warm-up", daemon=True).start()


async def _outcome(waiting: "asyncio.Future[Any]", timeout_s: float, gate: Gate) -> Any:
    """The replan's outcome; 504 past ``timeout_s``, 503 once a shutdown gives up on it."""
    async def abandoned() -> None:
        while not gate.abandoned:
            await asyncio.sleep(0.1)

    watcher = asyncio.ensure_future(abandoned())
    try:
        await asyncio.wait({waiting, watcher}, timeout=timeout_s, return_when=asyncio.FIRST_COMPLETED)
    finally:
        watcher.cancel()
    if waiting.done():
        return waiting.result()
    waiting.add_done_callback(lambda done: done.cancelled() or done.exception())  # retrieve it later
    if gate.abandoned:
        raise ServiceUnavailable("the service stopped before this replan ended (its --shutdown-timeout passed)",
                                 retry_after_s=DRAIN_RETRY_AFTER_S)
    raise RequestTimeout(f"no new plan within {timeout_s:g} s (the server's --request-timeout); the call "
                         "goes on and its slot stays taken until it ends", retry_after_s=None)


def create_app(settings: ServiceSettings, *, router: Any = None, gate: Gate | None = None) -> FastAPI:
    """The service app; ``router`` defaults to one built from ``settings.router``, ``gate``
    to one of ``settings.max_in_flight`` (``serve --workers`` shares one across processes)."""
    from lera_flow.router.build import build_router

    secret = settings.secret
    own_router = router is None
    if router is None:
        router = build_router(settings.router)
    router.mask(secret)  # a model that echoes the service token never hands it to a robot
    gate = gate if gate is not None else Gate(settings.max_in_flight)
    bearer = BearerCheck(secret)
    catalog = Catalog(search_path=settings.search_path, overrides=settings.overrides,
                      default_model=settings.default_model)
    replanner = Replanner(settings, router, catalog)
    executor = ThreadPoolExecutor(max_workers=settings.max_in_flight, thread_name_prefix="lera-flow-replan")
    traces = TraceLog(settings.trace_path, secrets=(secret,))

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        _warm_up(settings.default_model)
        yield
        executor.shutdown(wait=False, cancel_futures=True)  # the drain already waited for calls in flight
        traces.close()
        if own_router and router.cache is not None:
            router.cache.close()

    app = FastAPI(title="lera-flow replanning service", version=__version__, description=DESCRIPTION,
                  lifespan=lifespan)
    app.state.gate = gate
    authorized = token_dependency(bearer)
    install_error_handlers(app, secret=secret)
    errors = {status: {"model": ErrorBody} for status in ERROR_STATUSES}

    @app.get("/v1/health", response_model=Health, summary="Is the service up (no token needed)?")
    def health() -> Health:
        return Health(status="draining" if gate.draining else "ok", version=__version__,
                      in_flight=gate.in_flight, max_in_flight=gate.limit)

    @app.get("/v1/pipelines", response_model=PipelinesResponse, responses=errors,
             dependencies=[authorized], summary="The pipelines a request may name")
    def pipelines() -> PipelinesResponse:
        return PipelinesResponse(pipelines=catalog.describe(), default_pipeline=settings.default_pipeline,
                                 default_model=settings.default_model)

    @app.post(
        "/v1/replan", response_model=ReplanResponse, responses=errors, dependencies=[authorized],
        summary="A new plan after a failed action",
        openapi_extra={"requestBody": {"required": True, "content": {
            "application/json": {"schema": {"$ref": "#/components/schemas/ReplanRequest"}},
            "multipart/form-data": {"schema": {"$ref": "#/components/schemas/ReplanForm"}},
        }}},
    )
    async def replan(request: Request) -> Response:
        try:  # the whole body first, within its own timeout: a stalled upload takes no slot
            payload = await asyncio.wait_for(read_payload(request, max_files=settings.max_images + 1),
                                             settings.body_timeout_s)
        except asyncio.TimeoutError:
            raise body_timeout(settings.body_timeout_s) from None
        except ClientDisconnect:
            log.warning("lera-flow serve: request %s: the client went away before its body arrived",
                        request.state.request_id)
            return Response(status_code=400)  # nobody reads it
        gate.admit()
        started = time.perf_counter()
        future = executor.submit(replanner.run, payload, request_id=request.state.request_id,
                                 trace=request.state.trace)
        future.add_done_callback(lambda _: gate.release(time.perf_counter() - started))
        outcome = await _outcome(asyncio.wrap_future(future), settings.request_timeout_s, gate)
        if isinstance(outcome, Failure):
            return error_response(outcome.error, request, secret=secret, stages=outcome.stages)
        return Response(outcome.model_dump_json(), media_type="application/json")

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            schema = get_openapi(title=app.title, version=app.version, description=app.description,
                                 routes=app.routes)
            components = schema.setdefault("components", {}).setdefault("schemas", {})
            for model in (ReplanRequest, ReplanForm, HintsBody):
                body = model.model_json_schema(ref_template="#/components/schemas/{model}")
                components.update(body.pop("$defs", {}))
                components[model.__name__] = body
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
    app.add_middleware(BodyLimit, max_bytes=settings.max_request_bytes)
    app.add_middleware(DrainMiddleware, gate=gate)
    app.add_middleware(TraceMiddleware, log=traces)
    return app
