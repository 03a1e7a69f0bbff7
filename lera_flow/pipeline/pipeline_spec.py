"""Pipeline values: a named graph of stage nodes wired to agent inputs.

These pydantic models are what a pipeline YAML file parses into. Loading with
source locations and graph validation is ``lera_flow.pipeline.loader``;
executing a loaded pipeline is ``lera_flow.pipeline.runner``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence, TypeVar

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.messages import Decoding
from lera_flow.pipeline.voting import VoteRule
from lera_flow.stages.stage_spec import InputKind, NoAnswerKind, ParseMode, StageSpec

T = TypeVar("T")

AGENT_INPUTS: dict[str, InputKind] = {
    "instruction": "text",
    "image": "image",
    "images": "images",
    "observation": "text",
    "executed_actions": "plan",
    "executed_in_plan": "plan",
    "failed_action": "action",
    "remaining_plan": "plan",
    "plan": "plan",
    "available_actions": "text",
    "plus_actions": "text",
    "action_calls": "text",
    "key_facts": "text",
    "failure_hints": "text",
    "explain_failure_hints": "text",
    "rules": "text",
    "examples": "text",
    "format_examples": "text",
}
"""Values a pipeline can wire as ``input.<name>``. The agent provides the first
nine (``images``: the last frames, as the pipeline's ``frames`` asks;
``executed_in_plan``: what the current plan executed before it failed, the
official prompts' "successful actions"); the runner renders the rest from the
action schema (``action_calls`` from the episode's objects too)."""


class FrameHistory(BaseModel):
    """Which past frames ``input.images`` holds: the last ``count``, ``stride`` frames apart.

    The agent keeps one frame per executed action (and one of the start), so
    ``count: 4, stride: 1`` shows the scene after each of the last three actions
    and now. The official configs count simulation-video frames instead
    (``images_to_use``, ``images_step``; see docs/fidelity.md).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    count: int = Field(1, ge=1, le=32, description="frames in input.images, the newest last")
    stride: int = Field(1, ge=1, le=100, description="frames between two that are shown (1: consecutive)")

    def pick(self, frames: Sequence[T]) -> tuple[T, ...]:
        """The frames to show from a history (oldest first): the newest, then every
        ``stride``-th one back, ``count`` at most, oldest first."""
        newest = len(frames) - 1
        chosen = [frames[i] for i in range(newest, -1, -self.stride)][: self.count]
        return tuple(reversed(chosen))


class DecodingOverride(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    temperature: float | None = Field(None, ge=0.0, le=2.0)
    max_tokens: int | None = Field(None, ge=1, le=32768)
    top_p: float | None = Field(None, gt=0.0, le=1.0)
    seed: int | None = Field(None, ge=0, le=2**63 - 1)


class StageNode(BaseModel):
    """One stage in a pipeline: which spec it uses and where its inputs come from."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    uses: str
    model: str | None = Field(None, description="litellm model string; default: the run's model")
    decoding: DecodingOverride = DecodingOverride()
    reasks: int | None = Field(None, ge=0, le=10)
    reask_on: tuple[NoAnswerKind, ...] | None = Field(
        None, description="re-ask with the same prompt on these answers: refusal, blocked, empty "
        "(default: the spec's, normally none)",
    )
    parse: ParseMode | None = Field(
        None, description="tolerant or strict (the official runner's reading); default: the pipeline's, "
        "then the spec's",
    )
    max_output_chars: int | None = Field(
        None, ge=100, le=10_000_000, description="cap of the stage's answer (default: the spec's)"
    )
    inputs: dict[str, str] = Field(
        default_factory=dict, description="slot -> 'input.<name>' or '<stage>.output'"
    )
    samples: int | None = Field(
        None, ge=1, le=32,
        description="answers to draw for this plan stage (each its own call); a vote picks one (default 1)",
    )
    vote: VoteRule | None = Field(
        None,
        description="how the plan is chosen among the samples: majority (most frequent plan, ties to the "
        "first drawn), first_valid (first that the action schema's validator accepts), majority_valid "
        "(majority among the valid ones); default majority",
    )


class PipelineSpec(BaseModel):
    """A pipeline file as written."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    description: str = ""
    action_schema: str | None = Field(
        None, description="the action schema its plans are written in; a run uses its environment's "
        "(leave it out to always take the environment's)",
    )
    frames: FrameHistory = FrameHistory()
    """What ``input.images`` holds (the official ``images_to_use`` / ``images_step``)."""
    parse: ParseMode | None = Field(
        None, description="how every plan stage reads its answer unless the stage says: tolerant, or "
        "strict as the official LERa runner reads plans (no re-asks)",
    )
    stages: dict[str, StageNode]
    output: str = Field(description="'<stage>.output' of the stage whose plan is the result")
    vision: dict[str, bool] = Field(
        default_factory=dict,
        description="model string -> whether it sees images, over litellm's list (e.g. ollama/llava: true)",
    )


class ResolvedStage(BaseModel):
    """A stage node with its spec loaded, its template compiled and its settings merged."""

    model_config = ConfigDict(frozen=True)

    id: str
    node: StageNode
    spec: StageSpec
    decoding: Decoding
    reasks: int
    """Re-asks after a plan that does not parse (0 for text stages and the strict reading)."""
    max_output_chars: int
    reask_on: tuple[NoAnswerKind, ...] = ()
    outcome_reasks: int = 0
    """Re-asks with the same prompt after an answer whose kind is in ``reask_on``."""
    parse: ParseMode = "tolerant"
    model: str | None = None
    """The stage's model: the node's, or the run's default for ``${model}`` and none
    given; None only when the pipeline was loaded without a default (``validate``)."""
    template_hash: str = ""
    """sha256 of the spec and its template text (part of every cache key)."""
    samples: int = 1
    """Answers drawn per call of this stage (plan stages only)."""
    vote: VoteRule | None = None
    """How one plan is chosen among the samples; None: one answer, no vote."""

    @property
    def sends_images(self) -> bool:
        """Whether the stage's spec takes an image input (its model must see images)."""
        return any(i.kind in ("image", "images") for i in self.spec.inputs.values())


class Pipeline(BaseModel):
    """A loaded, validated, executable pipeline: stages in execution order, each with
    its model, its compiled template and its hash; the action schema loaded."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)

    spec: PipelineSpec
    stages: tuple[ResolvedStage, ...]
    """Topologically sorted: every stage comes after the stages it reads."""
    output_stage: str
    source: Path | None = None
    action_schema: Any = None
    """The ``ActionSchema`` plans are parsed with (``spec.action_schema`` names it)."""
    schema_hash: str = ""
    schema_texts: dict[str, str] = {}
    """``available_actions``, ``key_facts`` and ``examples`` rendered from the schema."""

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def uses_image(self) -> bool:
        return any(
            ref in ("input.image", "input.images")
            for s in self.stages
            for ref in s.node.inputs.values()
        )

    @property
    def uses_frame_history(self) -> bool:
        """A stage reads ``input.images``: the agent keeps a frame of every step."""
        return any(ref == "input.images" for s in self.stages for ref in s.node.inputs.values())
