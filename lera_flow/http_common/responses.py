"""FastAPI glue shared by lera-flow's servers: typed error responses and the token dependency.

``install_error_handlers`` makes every exception an ``ErrorBody`` response
(library errors by class name, validation errors as ``UsageError``, unknown
routes as ``ServiceError``, bugs as a bare 500 whose traceback goes to the
server's stderr). ``token_dependency`` is the FastAPI form of ``BearerCheck``,
so ``/docs`` offers an "Authorize" button.
"""

from __future__ import annotations

import sys
import traceback
from typing import Any, Callable, Sequence

from fastapi import Depends, FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from starlette.exceptions import HTTPException as StarletteHTTPException

from lera_flow.errors import LeraFlowError, ServiceError, UsageError
from lera_flow.http_common.auth import TOKEN_VARIABLE, BearerCheck
from lera_flow.http_common.error_status import error_body, error_headers
from lera_flow.pipeline.result import StageRecord


def error_response(
    exc: BaseException, request: Request, *, secret: str | None, stages: Sequence[StageRecord] = ()
) -> JSONResponse:
    """The typed error body of ``exc`` (noted in the request's trace line, if it has one)."""
    request_id = getattr(request.state, "request_id", None)
    body = error_body(exc, request_id=request_id, secrets=(secret,), stages=stages)
    trace = getattr(request.state, "trace", None)
    if isinstance(trace, dict):
        trace.update(error=body.error.type, message=body.error.message)
    return JSONResponse(body.model_dump(mode="json"), status_code=body.error.status,
                        headers=dict(error_headers(exc)))


def install_error_handlers(app: FastAPI, *, secret: str | None) -> None:
    @app.exception_handler(LeraFlowError)
    async def library_error(request: Request, exc: LeraFlowError) -> JSONResponse:
        return error_response(exc, request, secret=secret)

    @app.exception_handler(RequestValidationError)
    async def invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        first = exc.errors()[0] if exc.errors() else {"loc": (), "msg": "invalid request"}
        where = ".".join(str(p) for p in first.get("loc", ()))
        return error_response(UsageError(f"{where}: {first.get('msg')}"), request, secret=secret)

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        return error_response(ServiceError(str(exc.detail), status=exc.status_code), request, secret=secret)

    @app.exception_handler(Exception)
    async def bug(request: Request, exc: Exception) -> JSONResponse:
        traceback.print_exception(exc, file=sys.stderr)
        return error_response(exc, request, secret=secret)


def token_dependency(check: BearerCheck) -> Callable[..., Any]:
    """A FastAPI dependency that raises ``ServiceAuthError`` unless the bearer token matches."""
    scheme = HTTPBearer(auto_error=False, description=f"the server's token (${TOKEN_VARIABLE} or --token-file)")

    def authorized(credentials: HTTPAuthorizationCredentials | None = Depends(scheme)) -> None:
        check.check(f"{credentials.scheme} {credentials.credentials}" if credentials else None)

    return Depends(authorized)
