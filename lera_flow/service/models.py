"""The bodies of the replanning service's HTTP API, as pydantic models.

``ReplanRequest`` is what a robot sends to ``POST /v1/replan``;
``ReplanResponse`` what it gets back; an error is an ``ErrorBody``
(``lera_flow.http_common.error_body``). The client
(``lera_flow.client``) and the server share them, and the OpenAPI page is
generated from them. This module imports neither FastAPI nor httpx.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.messages import ReferenceHints
from lera_flow.pipeline.result import StageRecord

API_VERSION = "v1"
MAX_PLAN_CHARS = 100_000
MAX_ACTIONS = 1_000
MAX_OBJECTS = 5_000


class HintsBody(BaseModel):
    """Privileged state for the offline ``reference`` model only (a real VLM never sees it)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    plan: Union[Annotated[str, Field(max_length=MAX_PLAN_CHARS)], Annotated[list[str], Field(max_length=MAX_ACTIONS)]] = Field(
        description="a correct plan for the rest of the task: text or a list of action texts"
    )
    facts: list[str] = Field(default_factory=list, max_length=MAX_ACTIONS, description="true statements about the scene")
    failure: str = Field("", description="what really went wrong, in one sentence")

    def to_hints(self) -> ReferenceHints:
        from lera_flow.pipeline.api import split_actions

        actions = split_actions(self.plan) if isinstance(self.plan, str) else list(self.plan)
        return ReferenceHints(plan=tuple(actions), facts=tuple(self.facts), failure=self.failure)


class ReplanRequest(BaseModel):
    """A failed action and what the robot saw: everything one replan needs.

    The API base and keys are the server's own: a request names a pipeline and a
    model, nothing else about where or how the model is called.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    instruction: str = Field(min_length=1, max_length=20_000, description="the task in words")
    plan: Union[Annotated[str, Field(max_length=MAX_PLAN_CHARS)], Annotated[list[str], Field(max_length=MAX_ACTIONS)]] = Field(
        description="the current plan: text like \"locate('a'), pick('a')\" or a list of action texts"
    )
    failed_action: Union[int, str, None] = Field(
        None,
        description="the action that failed: its text, or its 1-based position in plan "
        "(default: the first action after executed)",
    )
    executed: Union[Annotated[str, Field(max_length=MAX_PLAN_CHARS)], Annotated[list[str], Field(max_length=MAX_ACTIONS)], None] = Field(
        None, description="actions already executed (default: the actions of plan before the failed one)"
    )
    objects: Union[Annotated[list[str], Field(max_length=MAX_OBJECTS)], None] = Field(
        None, description="the object vocabulary of the plan parser (default: the names quoted in plan)"
    )
    pipeline: Union[str, None] = Field(
        None, max_length=200, description="a pipeline name from GET /v1/pipelines (default: the server's --pipeline)"
    )
    model: Union[str, None] = Field(
        None, max_length=300, description="litellm model string (default: the server's --model)"
    )
    images: list[str] = Field(
        default_factory=list,
        description="camera frames, base64 PNG or JPEG (a data: URL is accepted too), oldest first; "
        "the last one is the current frame",
    )
    hints: Union[HintsBody, None] = Field(None, description="privileged state for model 'reference' only")


class ReplanForm(BaseModel):
    """``POST /v1/replan`` as ``multipart/form-data`` (e.g. ``curl -F``): the fields of
    ``ReplanRequest`` as form values, camera frames as file uploads named ``images``."""

    instruction: str
    plan: str
    failed_action: Union[str, None] = Field(None, description="action text, or its 1-based position in plan")
    executed: Union[str, None] = None
    objects: list[str] = Field(default_factory=list, description="repeat the field, or separate names by commas")
    pipeline: Union[str, None] = None
    model: Union[str, None] = None
    images: list[bytes] = Field(default_factory=list, description="PNG or JPEG uploads, oldest first")
    hints: Union[str, None] = Field(None, description="JSON of HintsBody (a value, or an uploaded file)")


class Usage(BaseModel):
    """Tokens and calls of one replan (None: a provider did not say)."""

    model_config = ConfigDict(frozen=True)

    prompt_tokens: Union[int, None] = None
    completion_tokens: Union[int, None] = None
    calls: int = 0
    """Model calls made, re-asks included (cache hits too)."""
    cache_hits: int = 0


class ReplanResponse(BaseModel):
    """The new plan and how it was made."""

    model_config = ConfigDict(frozen=True)

    request_id: str
    pipeline: str
    model: str
    plan: str = Field(description="the new plan in the Replan stage's canonical text")
    actions: list[Action] = Field(description="the new plan as structured actions")
    stages: list[StageRecord] = Field(description="each stage's call: prompt hash, raw output, tokens, cost")
    usage: Usage
    cost: Union[float, None] = Field(description="USD; null means unknown (not free)")
    cache_hit: bool = Field(description="every stage was answered from the response cache")
    latency_s: float = 0.0

    def new_plan(self) -> Plan:
        return Plan.of(self.actions)


class PipelineInfo(BaseModel):
    """A pipeline a request may name."""

    model_config = ConfigDict(frozen=True)

    name: str
    description: str = ""
    stages: list[str] = Field(default_factory=list, description="stage ids in execution order")
    uses_image: bool = False
    action_schema: str = ""
    error: Union[str, None] = Field(None, description="why the pipeline does not load on this server")


class PipelinesResponse(BaseModel):
    model_config = ConfigDict(frozen=True)

    pipelines: list[PipelineInfo]
    default_pipeline: str
    default_model: str


class Health(BaseModel):
    model_config = ConfigDict(frozen=True)

    status: Literal["ok", "draining"]
    version: str
    in_flight: int
    max_in_flight: int
