"""The environment server: any ``Environment`` behind the remote-env HTTP protocol.

``create_env_app(factory, info)`` serves environments built by ``factory``
(one per session) with the routes of ``protocol.ENDPOINTS``; ``info_of(entry)``
describes a registered environment. ``lera-flow serve-env`` uses both, and a
user who wraps their own simulator in Python can too (``docs/remote-env.md``).
Environment failures come back as typed error bodies (``SimulationError`` 500,
a bad task 422, an unknown session 404, no hints 501). Sessions are leased: a
thread reclaims those whose client stopped its heartbeats. Needs the ``[serve]`` extra.
"""

from __future__ import annotations

import threading
from contextlib import asynccontextmanager, contextmanager
from typing import AsyncIterator, Callable, Iterator

from fastapi import FastAPI, Response

from lera_flow import __version__
from lera_flow.envs.base import Environment, GoalStatus, StepOutcome, Task
from lera_flow.envs.entry import EnvironmentEntry
from lera_flow.envs.remote.protocol import (
    EnvInfo,
    ExecuteRequest,
    GoalList,
    HintsRequest,
    ImageBody,
    ObservationBody,
    ResetRequest,
    SessionCreated,
    SessionLease,
    TaskList,
)
from lera_flow.envs.remote.sessions import Sessions
from lera_flow.errors import ActionSchemaError, ServiceError, UsageError
from lera_flow.http_common.admission import BodyLimit, Gate
from lera_flow.http_common.auth import BearerCheck
from lera_flow.http_common.error_body import ErrorBody
from lera_flow.http_common.responses import install_error_handlers, token_dependency
from lera_flow.http_common.shutdown import DrainMiddleware
from lera_flow.messages import ReferenceHints

MAX_REQUEST_BYTES = 1024 * 1024
"""Environment calls are small (an action, a task id)."""
MAX_CALLS_IN_FLIGHT = 1024
DEFAULT_LEASE_S = 30.0
"""How long a session lives without a heartbeat (``serve-env --session-lease``)."""


def info_of(entry: EnvironmentEntry) -> EnvInfo:
    """What ``GET /v1/env`` says about a registered environment, its action schema's text
    included (as this server finds it: ``LERA_FLOW_PATH``, then the shipped files)."""
    traits = entry.traits()
    return EnvInfo(name=entry.name, description=entry.description,
                   action_schema_yaml=schema_text(traits.action_schema), **traits.model_dump())


def schema_text(name: str) -> str:
    """The text of action schema ``name`` as this server finds it, checked whole first."""
    from lera_flow.action_schemas.schema_file import load_action_schema
    from lera_flow.yaml_source import read_config_text

    schema = load_action_schema(name)
    assert schema.source is not None  # loaded from a file
    return read_config_text(schema.source, error=ActionSchemaError)


def create_env_app(
    factory: Callable[[], Environment],
    info: EnvInfo,
    *,
    token: str | None = None,
    max_sessions: int = 8,
    idle_timeout_s: float = 600.0,
    lease_s: float | None = DEFAULT_LEASE_S,
    gate: Gate | None = None,
) -> FastAPI:
    """Serve environments from ``factory`` (one per session) over the remote-env protocol.
    An action schema in ``info`` is checked here, so a wrong one stops the server, not a client."""
    if info.action_schema_yaml is not None:
        from lera_flow.action_schemas.schema_file import parse_action_schema
        from lera_flow.envs.remote.schema import ORIGIN

        sent = parse_action_schema(info.action_schema_yaml, ORIGIN).name
        if sent != info.action_schema:
            raise UsageError(f"EnvInfo names action schema {info.action_schema!r}, but its action_schema_yaml "
                             f"is called {sent!r}; make the two agree")
    info = info.model_copy(update={"session_lease_s": lease_s})
    sessions = Sessions(factory, max_sessions=max_sessions, idle_timeout_s=idle_timeout_s, lease_s=lease_s)
    gate = gate or Gate(MAX_CALLS_IN_FLIGHT)
    task_list: list[Task] = []

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        stop = threading.Event()
        if lease_s is not None:  # a client that died (kill -9) frees its session within its lease
            threading.Thread(target=_reap_until, args=(sessions, stop, lease_s / 4), daemon=True,
                             name="lera-flow-session-reaper").start()
        yield
        stop.set()
        sessions.close_all()

    app = FastAPI(title=f"lera-flow environment server: {info.name}", version=__version__, lifespan=lifespan,
                  description="The remote-environment protocol of lera-flow (docs/remote-env.md).")
    app.state.gate = gate
    app.state.sessions = sessions
    install_error_handlers(app, secret=token)
    authorized = token_dependency(BearerCheck(token))
    errors = {status: {"model": ErrorBody} for status in (401, 404, 413, 422, 429, 500, 501, 503)}
    route = {"responses": errors, "dependencies": [authorized]}

    @contextmanager
    def session_env(session: str) -> Iterator[Environment]:
        gate.admit()
        try:
            with sessions.use(session) as env:
                yield env
        finally:
            gate.release()

    @app.get("/v1/env", response_model=EnvInfo, **route)
    def describe() -> EnvInfo:
        return info

    @app.get("/v1/tasks", response_model=TaskList, **route)
    def tasks() -> TaskList:
        if not task_list:  # the suite is fixed: build one instance once to read it
            env = factory()
            try:
                task_list.extend(env.tasks())
            finally:
                env.close()
        return TaskList(tasks=task_list)

    @app.post("/v1/sessions", response_model=SessionCreated, status_code=201, **route)
    def create_session() -> SessionCreated:
        return SessionCreated(session=sessions.create())

    @app.post("/v1/sessions/{session}/heartbeat", response_model=SessionLease, **route)
    async def heartbeat(session: str) -> SessionLease:  # on the event loop: no thread to wait for
        if lease_s is None:
            raise ServiceError("this server keeps no session leases (session_lease_s is null)", status=501)
        sessions.renew(session)  # never waits for a call in flight on the session
        return SessionLease(session_lease_s=lease_s)

    @app.delete("/v1/sessions/{session}", status_code=204, **route)
    def end_session(session: str) -> Response:
        sessions.close(session)
        return Response(status_code=204)

    @app.post("/v1/sessions/{session}/reset", response_model=Task, **route)
    def reset(session: str, body: ResetRequest) -> Task:
        with session_env(session) as env:
            return env.reset(body.task_id, body.run)

    @app.post("/v1/sessions/{session}/execute", response_model=StepOutcome, **route)
    def execute(session: str, body: ExecuteRequest) -> StepOutcome:
        with session_env(session) as env:
            return env.execute(body.action)

    @app.get("/v1/sessions/{session}/observe", response_model=ObservationBody, **route)
    def observe(session: str, image: bool = False) -> ObservationBody:
        with session_env(session) as env:
            seen = env.observe(image=image)
        return ObservationBody(text=seen.text, image=ImageBody.of(seen.image) if seen.image is not None else None)

    @app.get("/v1/sessions/{session}/goals", response_model=GoalList, **route)
    def goals(session: str) -> GoalList:
        with session_env(session) as env:
            status: tuple[GoalStatus, ...] = tuple(env.goal_status())
        return GoalList(goals=list(status))

    @app.post("/v1/sessions/{session}/hints", response_model=ReferenceHints, **route)
    def hints(session: str, body: HintsRequest) -> ReferenceHints:
        if not info.hints:
            raise ServiceError(f"environment {info.name!r} gives no privileged hints; model 'reference' "
                               "cannot run on it", status=501)
        with session_env(session) as env:
            try:
                return env.reference_hints(body.failed_action, body.remaining_plan)
            except NotImplementedError:
                raise ServiceError(f"environment {info.name!r} gives no privileged hints", status=501) from None

    app.add_middleware(BodyLimit, max_bytes=MAX_REQUEST_BYTES)
    app.add_middleware(DrainMiddleware, gate=gate)
    return app


def _reap_until(sessions: Sessions, stop: threading.Event, every_s: float) -> None:
    """End the sessions of clients that missed their lease, every ``every_s``, until ``stop``."""
    while not stop.wait(every_s):
        sessions.reap()
