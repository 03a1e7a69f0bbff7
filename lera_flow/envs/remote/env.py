"""``RemoteEnv``: the ``Environment`` protocol spoken over HTTP to a server in another process.

Each ``RemoteEnv`` holds one session (one environment instance on the server)
and makes one call per protocol method, with a timeout on every call. Any
failure (an error answer, a timeout, a refused or broken connection, an
answer that does not validate) is a ``RemoteEnvError``, a ``SimulationError``:
the agent ends that episode with ``env_error`` and the run goes on. A session
the server no longer knows (it restarted) is replaced at the next reset.
"""

from __future__ import annotations

import os
import time
from typing import Sequence, TypeVar

import httpx
from pydantic import BaseModel, ValidationError

from lera_flow.envs.base import GoalStatus, Observation, StepOutcome, Task
from lera_flow.envs.remote.options import RemoteOptions
from lera_flow.envs.remote.protocol import (
    PROTOCOL_VERSION,
    EnvInfo,
    ExecuteRequest,
    GoalList,
    HintsRequest,
    ObservationBody,
    ResetRequest,
    SessionCreated,
    TaskList,
)
from lera_flow.errors import ImageError, RemoteEnvError
from lera_flow.messages import ReferenceHints
from lera_flow.schemas.plan import Action, Plan
from lera_flow.service.models import ErrorBody

M = TypeVar("M", bound=BaseModel)
CONNECT_BACKOFF_S = 0.5


class SessionLost(RemoteEnvError):
    """The server does not know our session (it restarted, or dropped it as idle)."""


class RemoteEnv:
    """An environment served over the remote-env protocol (``docs/remote-env.md``)."""

    name = "remote"

    def __init__(self, options: RemoteOptions | None = None) -> None:
        self.options = options or RemoteOptions()
        self.url = self.options.url
        token = os.environ.get(self.options.token_env, "") if self.options.token_env else ""
        headers = {"Authorization": f"Bearer {token}"} if token.strip() else {}
        timeout = httpx.Timeout(self.options.timeout_s, connect=self.options.connect_timeout_s)
        self._http = httpx.Client(base_url=self.url, headers=headers, timeout=timeout)
        self._info: EnvInfo | None = None
        self._session: str | None = None

    # -- what the server says about itself ----------------------------------
    @property
    def info(self) -> EnvInfo:
        if self._info is None:
            info = self._call("GET", "/v1/env", answer=EnvInfo)
            if info.protocol != PROTOCOL_VERSION:
                raise RemoteEnvError(f"speaks protocol {info.protocol}; this lera-flow speaks {PROTOCOL_VERSION}",
                                     url=self.url)
            self._info = info
        return self._info

    @property
    def action_schema(self) -> str:  # type: ignore[override]
        return self.info.action_schema

    @property
    def text_observations(self) -> bool:
        return self.info.text_observations

    @property
    def runs_per_task(self) -> int:
        return self.info.runs_per_task

    @property
    def oracle_policy(self) -> str:
        return self.info.oracle_policy

    # -- the Environment protocol ---------------------------------------------
    def tasks(self) -> Sequence[Task]:
        return self._call("GET", "/v1/tasks", answer=TaskList).tasks

    def reset(self, task_id: int, run: int) -> Task:
        body = ResetRequest(task_id=task_id, run=run)
        if self._session is not None:
            try:
                return self._call("POST", self._path("reset"), body, answer=Task)
            except SessionLost:
                pass  # the server restarted or dropped it: start a new session
        self._new_session()
        return self._call("POST", self._path("reset"), body, answer=Task)

    def execute(self, action: Action) -> StepOutcome:
        return self._call("POST", self._path("execute"), ExecuteRequest(action=action), answer=StepOutcome)

    def goal_status(self) -> tuple[GoalStatus, ...]:
        return tuple(self._call("GET", self._path("goals"), answer=GoalList).goals)

    def observe(self, *, image: bool) -> Observation:
        body = self._call("GET", self._path("observe"), params={"image": "true" if image else "false"},
                          answer=ObservationBody)
        if body.image is None:
            return Observation(text=body.text)
        import base64
        import binascii

        from lera_flow.images import decode_image

        try:
            data = base64.b64decode(body.image.png_base64, validate=True)
            frame = decode_image(data, source="the frame it sent", label=body.image.label)
        except (binascii.Error, ValueError, ImageError) as exc:
            raise self._lost(f"observe: {exc}") from None
        return Observation(text=body.text, image=frame)

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        body = HintsRequest(failed_action=failed_action, remaining_plan=remaining_plan)
        return self._call("POST", self._path("hints"), body, answer=ReferenceHints)

    def close(self) -> None:
        if self._session is not None:
            try:
                self._http.delete(f"/v1/sessions/{self._session}", timeout=2.0)
            except httpx.HTTPError:
                pass  # the server is gone; it drops idle sessions itself
            self._session = None
        self._http.close()

    # -- transport ---------------------------------------------------------------
    def _new_session(self) -> str:
        self._session = self._call("POST", "/v1/sessions", answer=SessionCreated).session
        return self._session

    def _path(self, what: str) -> str:
        if self._session is None:
            raise RemoteEnvError(f"{what} before reset: there is no session", url=self.url)
        return f"/v1/sessions/{self._session}/{what}"

    def _lost(self, message: str, cls: type[RemoteEnvError] = RemoteEnvError) -> RemoteEnvError:
        """The error for a failed call; the session is forgotten (the episode ends anyway)."""
        self._session = None
        return cls(message, url=self.url)

    def _call(self, method: str, path: str, body: BaseModel | None = None, *, answer: type[M],
              params: dict[str, str] | None = None) -> M:
        content = body.model_dump_json() if body is not None else None
        headers = {"Content-Type": "application/json"} if body is not None else None
        for attempt in range(self.options.connect_retries + 1):
            try:
                response = self._http.request(method, path, content=content, headers=headers, params=params)
                break
            except httpx.ConnectError as exc:
                if attempt < self.options.connect_retries:
                    time.sleep(CONNECT_BACKOFF_S)
                    continue
                raise self._lost(f"{method} {path}: cannot connect ({exc}); is the environment server "
                                 "(lera-flow serve-env) running?") from None
            except httpx.TimeoutException:
                raise self._lost(f"{method} {path}: no answer within {self.options.timeout_s:g} s "
                                 "(--env-opt timeout_s)") from None
            except httpx.TransportError as exc:
                raise self._lost(f"{method} {path}: the connection broke mid-call ({exc})") from None
        if not response.is_success:
            kind, message = _error_of(response)
            cls = SessionLost if response.status_code == 404 and "/sessions/" in path else RemoteEnvError
            raise self._lost(f"{method} {path} answered {response.status_code} {kind}: {message}", cls)
        try:
            return answer.model_validate_json(response.content)
        except ValidationError as exc:
            first = exc.errors(include_url=False)[0]
            raise self._lost(f"{method} {path}: the answer is not a valid {answer.__name__} "
                             f"({'.'.join(str(p) for p in first['loc'])}: {first['msg']})") from None


def _error_of(response: httpx.Response) -> tuple[str, str]:
    """(type, message) of an error answer, from its ``ErrorBody`` or its first bytes."""
    try:
        detail = ErrorBody.model_validate_json(response.content).error
        return detail.type, detail.message
    except ValidationError:
        return "error", response.text[:200] or response.reason_phrase
