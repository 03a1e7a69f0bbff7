"""Stage spec values: what a prompt stage takes, what it returns, how it decodes.

A stage spec is a YAML file under ``stages/`` plus a Jinja2 template. This
module only defines the pydantic models; loading with source locations is
``lera_flow.stages.loader`` and rendering is ``lera_flow.stages.render``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.messages import Decoding

InputKind = Literal["text", "plan", "action", "image", "images"]
"""Kinds of values a stage input accepts (and a pipeline input provides)."""

OutputKind = Literal["text", "plan"]
NoAnswerKind = Literal["refusal", "blocked", "empty"]
"""Answers that are not answers (``lera_flow.pipeline.answers``); a stage may re-ask on them."""
ParseMode = Literal["tolerant", "strict"]
"""How a plan answer is read: ``tolerant`` (``lera_flow.action_schemas.parser``) or ``strict``, as the
official LERa runner reads it (``lera_flow.action_schemas.strict``; never re-asked)."""
DEFAULT_MAX_OUTPUT_CHARS = 20_000
"""About 5,000 tokens: far above a plan or an explanation, far below a runaway answer."""


class StageInput(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    kind: InputKind
    description: str = ""
    required: bool = True


class StageSpec(BaseModel):
    """A prompt stage: typed inputs, one output kind, a template, decoding."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    description: str = ""
    inputs: dict[str, StageInput]
    output: OutputKind
    template: str = Field(description="Jinja2 template file, relative to the spec file")
    decoding: Decoding = Decoding()
    reasks: int = Field(2, ge=0, le=10, description="re-asks when a plan fails to parse")
    max_output_chars: int = Field(
        DEFAULT_MAX_OUTPUT_CHARS, ge=100, le=10_000_000,
        description="longer answers are cut to this many characters before they are parsed, "
        "passed on, re-asked with or stored (the full length is recorded)",
    )
    reask_on: tuple[NoAnswerKind, ...] = Field(
        (), description="answers that are re-asked with the same prompt (up to `reasks` times) "
        "instead of ending the replan: refusal, blocked, empty (default: none)",
    )
    parse: ParseMode = Field(
        "tolerant", description="how a plan answer is read: tolerant, or strict as the official LERa "
        "runner reads it (no re-asks)",
    )
    reask_template: str | None = Field(
        None,
        description="Jinja2 text of the follow-up user message after a plan failed to parse; "
        "variables: error, previous (default wording when unset)",
    )
    source: Path | None = Field(None, exclude=True, description="where the spec was loaded from")
