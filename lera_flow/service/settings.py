"""``ServiceSettings``: every knob of ``lera-flow serve`` as one validated value.

Where it listens, the token (a ``SecretStr``: never dumped), the defaults a
request may leave out (pipeline, model), the protections (calls in flight,
request and body timeouts, body size, images per request and pixels per image, the
models a request may choose) and the router settings shared by every request.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, SecretStr, model_validator

from lera_flow import defaults
from lera_flow.images import MAX_PIXELS
from lera_flow.router.settings import RouterSettings
from lera_flow.state_home import serve_trace_path

DEFAULT_PORT = 8080


class ServiceSettings(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    host: str = "127.0.0.1"
    port: int = Field(DEFAULT_PORT, ge=0, le=65535)
    token: SecretStr | None = Field(None, exclude=True)
    default_pipeline: str = Field(default_factory=lambda: defaults.DEFAULT_PIPELINE)
    default_model: str = Field(default_factory=lambda: defaults.DEFAULT_MODEL)
    allow_models: tuple[str, ...] = Field(
        (), description="glob patterns a request's model must match (empty: only default_model; '*': any)")
    max_in_flight: int = Field(
        defaults.MAX_CONCURRENCY, ge=1, le=1024,
        description="replans in flight before 429; default: the router's calls in flight (--max-concurrency)")
    request_timeout_s: float = Field(120.0, gt=0.0, le=3600.0, description="seconds per replan before 504")
    body_timeout_s: float = Field(
        30.0, gt=0.0, le=3600.0, description="seconds a request body may take to arrive before 408 (it is read "
        "before the request takes a slot, so stalled uploads lock nobody out)")
    max_request_bytes: int = Field(8 * 1024 * 1024, ge=1024, description="largest request body before 413")
    max_images: int = Field(8, ge=1, le=64, description="images per request")
    max_image_pixels: int = Field(MAX_PIXELS, ge=1, le=MAX_PIXELS, description="width x height per image")
    trace_path: str | None = Field(default_factory=serve_trace_path,
                                   description="JSONL trace file (default: in the state directory); '-': stdout")
    shutdown_timeout_s: float = Field(30.0, gt=0.0, le=3600.0, description="longest drain after SIGTERM")
    search_path: tuple[str, ...] = ()
    overrides: tuple[str, ...] = ()
    router: RouterSettings = Field(default_factory=RouterSettings, description="the router shared by every "
                                   "request (its cache mode: $LERA_FLOW_CACHE or record, as `lera-flow serve`)")

    @model_validator(mode="before")
    @classmethod
    def _in_flight_follows_the_router(cls, data: Any) -> Any:
        """``max_in_flight`` left out (or None) is the router's ``max_concurrency``, as for ``serve``."""
        if isinstance(data, dict) and data.get("max_in_flight") is None:
            router = data.get("router")
            given = (router.get("max_concurrency") if isinstance(router, dict)
                     else getattr(router, "max_concurrency", None))
            data = {**data, "max_in_flight": given if given is not None else defaults.MAX_CONCURRENCY}
        return data

    @property
    def secret(self) -> str | None:
        return self.token.get_secret_value() if self.token is not None else None
