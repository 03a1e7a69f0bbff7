"""``ReplanClient``: the Python client of ``lera-flow serve``, on httpx.

``ReplanClient(url).replan(instruction=..., plan=..., failed_action=...,
images=[...])`` returns the service's ``ReplanResponse``. A refusal or failure
is raised as the library's own exception, by the class name in the error body
(``PlanError``, ``ImageError``, ``ServiceBusy``, ...). 429 and 503 are retried,
after the server's ``Retry-After`` when it gives one; nothing else is retried,
since a replan may have run.
"""

from __future__ import annotations

import base64
import os
import time
from email.utils import parsedate_to_datetime
from typing import Any, Mapping, Sequence

import httpx
from pydantic import ValidationError

from lera_flow.errors import LeraFlowError, ServiceError, ServiceUnavailable, error_from_name
from lera_flow.http_common.error_body import ErrorBody
from lera_flow.messages import Image
from lera_flow.service.models import Health, PipelinesResponse, ReplanRequest, ReplanResponse

DEFAULT_URL = "http://127.0.0.1:8080"
RETRY_STATUSES = frozenset({429, 503})
TOKEN_VARIABLE = "LERA_FLOW_TOKEN"


def retry_after_s(value: str | None) -> float | None:
    """``Retry-After`` as seconds: a number, or an HTTP date; None when absent or unreadable."""
    if not value:
        return None
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        return max(0.0, parsedate_to_datetime(value).timestamp() - time.time())
    except (TypeError, ValueError):
        return None


def image_base64(image: Image | bytes | str | os.PathLike[str]) -> str:
    """A frame as base64 (an ``Image``, PNG/JPEG bytes, or a file path); the server verifies it."""
    if isinstance(image, Image):
        data = image.png
    elif isinstance(image, (bytes, bytearray)):
        data = bytes(image)
    else:
        with open(os.fspath(image), "rb") as fh:
            data = fh.read()
    return base64.b64encode(data).decode("ascii")


class ReplanClient:
    """Calls a replanning service. ``token`` defaults to ``$LERA_FLOW_TOKEN``.

    ``retries``: how many times a 429 or 503 is retried; the wait is the server's
    ``Retry-After`` (or ``backoff_s`` doubling), and a wait over
    ``max_retry_after_s`` fails at once.
    """

    def __init__(
        self,
        url: str = DEFAULT_URL,
        *,
        token: str | None = None,
        timeout_s: float = 180.0,
        retries: int = 3,
        backoff_s: float = 0.5,
        max_retry_after_s: float = 60.0,
        transport: httpx.BaseTransport | None = None,
    ) -> None:
        token = token if token is not None else os.environ.get(TOKEN_VARIABLE) or None
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self.url = url.rstrip("/")
        self.retries = retries
        self.backoff_s = backoff_s
        self.max_retry_after_s = max_retry_after_s
        self._http = httpx.Client(base_url=self.url, headers=headers, timeout=timeout_s, transport=transport)

    def close(self) -> None:
        self._http.close()

    def __enter__(self) -> "ReplanClient":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- the API -----------------------------------------------------------
    def replan(
        self,
        *,
        instruction: str,
        plan: str | Sequence[str],
        failed_action: str | int | None = None,
        images: Sequence[Image | bytes | str | os.PathLike[str]] = (),
        objects: Sequence[str] | None = None,
        executed: str | Sequence[str] | None = None,
        pipeline: str | None = None,
        model: str | None = None,
        hints: Mapping[str, Any] | None = None,
    ) -> ReplanResponse:
        """A new plan after ``failed_action`` (its text, or its 1-based position in ``plan``)."""
        body = ReplanRequest.model_validate({
            "instruction": instruction,
            "plan": plan if isinstance(plan, str) else list(plan),
            "failed_action": failed_action,
            "executed": executed if executed is None or isinstance(executed, str) else list(executed),
            "objects": list(objects) if objects is not None else None,
            "pipeline": pipeline,
            "model": model,
            "images": [image_base64(image) for image in images],
            "hints": dict(hints) if hints is not None else None,
        })
        response = self._send("POST", "/v1/replan", content=body.model_dump_json(exclude_none=True),
                              headers={"Content-Type": "application/json"})
        return self._parse(response, ReplanResponse)

    def pipelines(self) -> PipelinesResponse:
        return self._parse(self._send("GET", "/v1/pipelines"), PipelinesResponse)

    def health(self) -> Health:
        return self._parse(self._send("GET", "/v1/health"), Health)

    # -- transport -----------------------------------------------------------
    def _send(self, method: str, path: str, **kwargs: Any) -> httpx.Response:
        attempt = 0
        refused_after: httpx.Response | None = None
        while True:
            try:
                response = self._http.request(method, path, **kwargs)
            except httpx.ConnectError as exc:
                before = f" after it answered {refused_after.status_code}" if refused_after is not None else ""
                raise ServiceUnavailable(f"cannot connect to {self.url}{before} (shut down or not started?): "
                                         f"{exc}") from None
            except httpx.TimeoutException as exc:
                raise ServiceError(f"{self.url}{path}: no answer in time ({type(exc).__name__}); "
                                   "the replan may have run", status=0) from None
            except httpx.TransportError as exc:
                raise ServiceError(f"{self.url}{path}: the connection broke before the answer ({exc}); "
                                   "the replan may have run", status=0) from None
            if response.status_code not in RETRY_STATUSES or attempt >= self.retries:
                return response
            wait = retry_after_s(response.headers.get("retry-after"))
            wait = self.backoff_s * 2 ** attempt if wait is None else wait
            if wait > self.max_retry_after_s:
                return response
            attempt += 1
            refused_after = response
            time.sleep(wait)

    def _parse(self, response: httpx.Response, model: Any) -> Any:
        if response.is_success:
            try:
                return model.model_validate_json(response.content)
            except ValidationError as exc:
                raise ServiceError(f"{self.url}: the answer is not a {model.__name__}: {exc.error_count()} "
                                   "problems", status=response.status_code) from None
        raise self._error(response)

    def _error(self, response: httpx.Response) -> LeraFlowError:
        try:
            detail = ErrorBody.model_validate_json(response.content).error
        except ValidationError:
            return ServiceError(f"{self.url} answered {response.status_code} without an error body: "
                                f"{response.text[:200]!r}", status=response.status_code)
        attributes = {**detail.attributes, "status": detail.status, "retry_after_s": detail.retry_after_s,
                      "request_id": detail.request_id, "stages": tuple(detail.stages)}
        return error_from_name(detail.type, detail.message, attributes)
