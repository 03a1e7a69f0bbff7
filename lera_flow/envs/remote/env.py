"""``RemoteEnv``: the ``Environment`` protocol spoken over HTTP to a server in another process.

Each ``RemoteEnv`` holds one session (one environment instance on the server)
and makes one call per protocol method; ``timeout_s`` bounds the whole call and an
answer is read up to ``MAX_ANSWER_BYTES``. Any failure (an error answer, a timeout,
a refused or broken connection, an answer too large or that does not validate) is a
``RemoteEnvError``, a ``SimulationError``: the agent ends that episode with
``env_error``, the session is deleted on the server, and the run goes on. A session
the server no longer knows (it restarted) is replaced at the next reset. When the
server leases sessions, a ``Heartbeat`` thread renews ours while it is open, so a
slow model call never loses it and a killed client's session is reclaimed.
"""

from __future__ import annotations

import os
import time
from typing import Sequence, TypeVar

import httpx
from pydantic import BaseModel, ValidationError

from lera_flow.envs.base import GoalStatus, Observation, StepOutcome, Task
from lera_flow.envs.remote.heartbeat import Heartbeat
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
from lera_flow.action_schemas.action_schema import ActionSchema
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.remote.schema import served_schema
from lera_flow.errors import ImageError, RemoteEnvError
from lera_flow.http_common.error_body import ErrorBody
from lera_flow.messages import ReferenceHints
from lera_flow.router.deadline import AnswerRefused, BoundedTransport, call_within

M = TypeVar("M", bound=BaseModel)
CONNECT_BACKOFF_S = 0.5
MAX_ANSWER_BYTES = 64 * 1024 * 1024
"""The largest answer read (a camera frame in base64 is a few MB)."""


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
        self._http = httpx.Client(base_url=self.url, headers=headers, timeout=timeout,
                                  transport=BoundedTransport(max_bytes=MAX_ANSWER_BYTES))
        self._info: EnvInfo | None = None
        self._schema: ActionSchema | None = None
        self._session: str | None = None
        self._heartbeat: Heartbeat | None = None

    # -- what the server says about itself ----------------------------------
    def info(self) -> EnvInfo:
        """The server's ``GET /v1/env`` (asked once): its traits refine the entry's."""
        if self._info is None:
            info = self._call("GET", "/v1/env", answer=EnvInfo)
            if info.protocol != PROTOCOL_VERSION:
                raise RemoteEnvError(f"speaks protocol {info.protocol}; this lera-flow speaks {PROTOCOL_VERSION}",
                                     url=self.url)
            self._info = info
        return self._info

    def supplied_action_schema(self) -> ActionSchema:
        """The action schema the server sent, checked (``schema.py``); the run's pipelines
        parse plans with it, and no schema file of this machine is read for it."""
        if self._schema is None:
            self._schema = served_schema(self.info(), self.url)
        return self._schema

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
            self._end_session()
            raise RemoteEnvError(f"observe: {exc}", url=self.url) from None
        return Observation(text=body.text, image=frame)

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        body = HintsRequest(failed_action=failed_action, remaining_plan=remaining_plan)
        return self._call("POST", self._path("hints"), body, answer=ReferenceHints)

    def close(self) -> None:
        self._end_session()
        self._http.close()

    # -- transport ---------------------------------------------------------------
    def _new_session(self) -> str:
        self._session = session = self._call("POST", "/v1/sessions", answer=SessionCreated).session
        lease_s = self.info().session_lease_s
        if lease_s is not None:  # held by its lease from the first beat on, renewed until it ends
            self._heartbeat = Heartbeat(lambda: self._renew(session, lease_s), lease_s)
        return session

    def _renew(self, session: str, lease_s: float) -> bool:
        """One heartbeat (on the heartbeat's thread); False once the server has no such session."""
        try:
            response = self._http.post(f"/v1/sessions/{session}/heartbeat", timeout=min(5.0, lease_s / 3))
        except (httpx.HTTPError, AnswerRefused):
            return True  # a blip (or a server that is gone): the next beat tries again
        return response.status_code not in (404, 501)

    def _forget_session(self) -> str | None:
        """Stop renewing our session and forget it; its id (None if there was none)."""
        session, self._session = self._session, None
        if self._heartbeat is not None:
            self._heartbeat.stop()
            self._heartbeat = None
        return session

    def _path(self, what: str) -> str:
        if self._session is None:
            raise RemoteEnvError(f"{what} before reset: there is no session", url=self.url)
        return f"/v1/sessions/{self._session}/{what}"

    def _end_session(self) -> None:
        """Delete our session on the server (best effort) and forget it: an episode that
        ends, however it ends, holds none of the server's sessions."""
        session = self._forget_session()
        if session is not None:
            try:
                self._http.delete(f"/v1/sessions/{session}", timeout=2.0)
            except httpx.HTTPError:
                pass  # the server is gone; it drops idle sessions itself

    def _call(self, method: str, path: str, body: BaseModel | None = None, *, answer: type[M],
              params: dict[str, str] | None = None) -> M:
        """One protocol call within ``timeout_s``; any failure ends the session (the episode ends anyway)."""
        timeout = self.options.timeout_s
        try:
            response = call_within(timeout, lambda: self._exchange(method, path, body, params), lambda: RemoteEnvError(
                f"{method} {path}: no answer within {timeout:g} s (--env-opt timeout_s)", url=self.url))
            return self._answer(method, path, response, answer)
        except SessionLost:
            self._forget_session()  # the server has no such session to delete
            raise
        except RemoteEnvError:
            self._end_session()
            raise

    def _exchange(self, method: str, path: str, body: BaseModel | None,
                  params: dict[str, str] | None) -> httpx.Response:
        """The HTTP exchange, read whole (on the thread ``call_within`` gives it; no state changes)."""
        content = body.model_dump_json() if body is not None else None
        headers = {"Content-Type": "application/json"} if body is not None else None
        where = f"{method} {path}"
        for attempt in range(self.options.connect_retries + 1):
            try:
                with self._http.stream(method, path, content=content, headers=headers, params=params) as response:
                    response.read()
                return response
            except httpx.ConnectError as exc:
                if attempt < self.options.connect_retries:
                    time.sleep(CONNECT_BACKOFF_S)
                    continue
                raise RemoteEnvError(f"{where}: cannot connect ({exc}); is the environment server "
                                     "(lera-flow serve-env) running?", url=self.url) from None
            except AnswerRefused as exc:
                raise RemoteEnvError(f"{where}: {exc}", url=self.url) from None
            except httpx.TimeoutException:
                raise RemoteEnvError(f"{where}: no answer within {self.options.timeout_s:g} s "
                                     "(--env-opt timeout_s)", url=self.url) from None
            except httpx.TransportError as exc:
                raise RemoteEnvError(f"{where}: the connection broke mid-call ({exc})", url=self.url) from None
        raise AssertionError("unreachable: the last attempt returns or raises")

    def _answer(self, method: str, path: str, response: httpx.Response, answer: type[M]) -> M:
        if not response.is_success:
            kind, message = _error_of(response)
            cls = SessionLost if response.status_code == 404 and "/sessions/" in path else RemoteEnvError
            raise cls(f"{method} {path} answered {response.status_code} {kind}: {message}", url=self.url)
        try:
            return answer.model_validate_json(response.content)
        except ValidationError as exc:
            first = exc.errors(include_url=False)[0]
            raise RemoteEnvError(f"{method} {path}: the answer is not a valid {answer.__name__} "
                                 f"({'.'.join(str(p) for p in first['loc'])}: {first['msg']})", url=self.url) from None


def _error_of(response: httpx.Response) -> tuple[str, str]:
    """(type, message) of an error answer, from its ``ErrorBody`` or its first bytes."""
    try:
        detail = ErrorBody.model_validate_json(response.content).error
        return detail.type, detail.message
    except ValidationError:
        return "error", response.text[:200] or response.reason_phrase
