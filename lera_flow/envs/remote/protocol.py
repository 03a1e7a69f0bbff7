"""The remote-environment HTTP protocol: its endpoints and the pydantic models of their bodies.

Both sides use these models: ``RemoteEnv`` (the client, ``--env remote``) and
the server of ``lera-flow serve-env``. ``ENDPOINTS`` lists every route with
its request and answer models; ``schema_markdown()`` renders the JSON schemas
that ``docs/remote-env.md`` shows (a test keeps the two equal). Errors are the
replanning service's ``ErrorBody``.
"""

from __future__ import annotations

import json
from typing import NamedTuple, Union

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import EnvTraits, GoalStatus, StepOutcome, Task
from lera_flow.http_common.error_body import ErrorBody
from lera_flow.messages import Image, ReferenceHints

PROTOCOL_VERSION = 1
MAX_SCHEMA_CHARS = 1024 * 1024
"""The longest action schema a server may send (the shipped ones are 7 and 23 kB)."""


class EnvInfo(EnvTraits):
    """``GET /v1/env``: what the environment is and what it offers."""

    # Its ``EnvTraits`` part is what ``RemoteEnv.info()`` hands the run (runs per task, ...).

    model_config = ConfigDict(frozen=True)

    protocol: int = Field(PROTOCOL_VERSION, description="protocol version; a client refuses another")
    name: str = Field(description="the environment's own name, e.g. tabletop or alfred-chaos")
    action_schema: str = Field(
        pattern=r"^[a-z0-9][a-z0-9_-]{0,63}$",
        description="name of the action schema its plans are written in (never a path); the same as the "
                    "name inside action_schema_yaml")
    action_schema_yaml: Union[str, None] = Field(
        None, max_length=MAX_SCHEMA_CHARS,
        description="the action schema itself: the text of its YAML (or JSON) file. The client checks it as it "
                    "checks a schema file and never reads a schema of its own; a server that sends only the "
                    "name is served the client's built-in schema of that name, or refused (deprecated)")
    description: str = ""
    session_lease_s: Union[float, None] = Field(
        None, gt=0.0, le=3600.0,
        description="seconds a session lives without a heartbeat (POST .../heartbeat) once its client sent "
                    "one: a client renews every third of it, and the server reclaims the session of a client "
                    "that stopped (it died); null: the server has no leases (only idle sessions are dropped)")


class TaskList(BaseModel):
    """``GET /v1/tasks``."""

    model_config = ConfigDict(frozen=True)

    tasks: list[Task]


class SessionCreated(BaseModel):
    """``POST /v1/sessions``: one environment instance for one client."""

    model_config = ConfigDict(frozen=True)

    session: str = Field(pattern=r"^[A-Za-z0-9_-]{1,128}$",
                         description="the id to put in every session path (letters, digits, _ and -)")


class SessionLease(BaseModel):
    """``POST /v1/sessions/{session}/heartbeat``: the session's client is alive; renewed for this long."""

    model_config = ConfigDict(frozen=True)

    session_lease_s: float = Field(gt=0.0, description="seconds until the server reclaims it without another")


class ResetRequest(BaseModel):
    """``POST /v1/sessions/{session}/reset``: start scenario (task, run); answered with the ``Task``."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    task_id: int
    run: int = Field(ge=0, description="all randomness of the scenario is seeded from (task_id, run)")


class ExecuteRequest(BaseModel):
    """``POST /v1/sessions/{session}/execute``: one plan action; answered with the true ``StepOutcome``."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    action: Action


class ImageBody(BaseModel):
    """An image by value: base64 PNG bytes (the client verifies them)."""

    model_config = ConfigDict(frozen=True)

    png_base64: str
    label: str = "camera frame"

    @classmethod
    def of(cls, image: Image) -> "ImageBody":
        import base64

        return cls(png_base64=base64.b64encode(image.png).decode("ascii"), label=image.label)


class ObservationBody(BaseModel):
    """``GET /v1/sessions/{session}/observe?image=true|false``: text and, when asked, a frame."""

    model_config = ConfigDict(frozen=True)

    text: str = ""
    image: Union[ImageBody, None] = None


class GoalList(BaseModel):
    """``GET /v1/sessions/{session}/goals``: every goal condition and whether it holds now."""

    model_config = ConfigDict(frozen=True)

    goals: list[GoalStatus]


class HintsRequest(BaseModel):
    """``POST /v1/sessions/{session}/hints``: privileged truth for model ``reference`` (optional;
    a server without it answers 501)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    failed_action: Union[Action, None] = None
    remaining_plan: Plan = Plan()


class Endpoint(NamedTuple):
    method: str
    path: str
    request: type[BaseModel] | None
    answer: type[BaseModel] | None
    what: str


ENDPOINTS: tuple[Endpoint, ...] = (
    Endpoint("GET", "/v1/env", None, EnvInfo, "name, action schema, runs per task, what it offers"),
    Endpoint("GET", "/v1/tasks", None, TaskList, "the task suite"),
    Endpoint("POST", "/v1/sessions", None, SessionCreated, "a new environment instance for this client"),
    Endpoint("DELETE", "/v1/sessions/{session}", None, None, "end a session (204)"),
    Endpoint("POST", "/v1/sessions/{session}/heartbeat", None, SessionLease,
             "the client is alive: renew the session's lease (every third of session_lease_s)"),
    Endpoint("POST", "/v1/sessions/{session}/reset", ResetRequest, Task, "start scenario (task, run)"),
    Endpoint("POST", "/v1/sessions/{session}/execute", ExecuteRequest, StepOutcome, "execute one action"),
    Endpoint("GET", "/v1/sessions/{session}/observe", None, ObservationBody,
             "the scene as text, and a frame with ?image=true"),
    Endpoint("GET", "/v1/sessions/{session}/goals", None, GoalList, "goal conditions now"),
    Endpoint("POST", "/v1/sessions/{session}/hints", HintsRequest, ReferenceHints,
             "privileged state for model 'reference' (optional: 501 if not offered)"),
)
SCHEMA_MODELS: tuple[type[BaseModel], ...] = (
    EnvInfo, TaskList, SessionCreated, SessionLease, ResetRequest, Task, ExecuteRequest, StepOutcome, ObservationBody,
    GoalList, HintsRequest, ReferenceHints, ErrorBody,
)


def schema_markdown() -> str:
    """The endpoint table and each body's JSON schema, as ``docs/remote-env.md`` shows them."""
    lines = ["| method | path | request body | answer | what |", "|---|---|---|---|---|"]
    for e in ENDPOINTS:
        request = f"`{e.request.__name__}`" if e.request else "-"
        answer = f"`{e.answer.__name__}`" if e.answer else "-"
        lines.append(f"| {e.method} | `{e.path}` | {request} | {answer} | {e.what} |")
    for model in SCHEMA_MODELS:
        schema = json.dumps(model.model_json_schema(), indent=2, sort_keys=True)
        lines += ["", f"### `{model.__name__}`", "", "```json", schema, "```"]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # python -m lera_flow.envs.remote.protocol > the block in docs/remote-env.md
    print(schema_markdown(), end="")
