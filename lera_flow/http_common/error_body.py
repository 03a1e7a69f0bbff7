"""``ErrorBody``: the typed body of every refusal or failure on lera-flow's HTTP APIs.

Both servers (``serve`` and ``serve-env``) answer errors with it and both clients
(``lera_flow.client``, the remote environment) read it; its ``type`` is the library's
exception class name. Imports neither FastAPI nor httpx.
"""

from __future__ import annotations

from typing import Any, Union

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.pipeline.result import StageRecord

Scalar = Union[str, int, float, bool, None]


class ErrorDetail(BaseModel):
    """Why a request got no new plan."""

    model_config = ConfigDict(frozen=True)

    type: str = Field(description="the library's exception class name, e.g. PlanError, ImageError")
    message: str
    status: int
    retryable: bool = False
    retry_after_s: Union[float, None] = None
    request_id: Union[str, None] = None
    attributes: dict[str, Scalar] = Field(
        default_factory=dict, description="the exception's fields (step, reason, provider, suggestion, ...)"
    )
    stages: list[StageRecord] = Field(default_factory=list, description="stages run before the failure")


class ErrorBody(BaseModel):
    model_config = ConfigDict(frozen=True)

    error: ErrorDetail


def error_attributes(exc: BaseException) -> dict[str, Any]:
    """The simple public fields of an exception (what ``ErrorDetail.attributes`` carries)."""
    out: dict[str, Any] = {}
    for key, value in vars(exc).items():
        if key.startswith("_") or key == "http_status":
            continue
        if value is None or isinstance(value, (str, int, float, bool)):
            out[key] = value
        elif key == "location":
            out[key] = str(value)
    return out
