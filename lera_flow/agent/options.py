"""``AgentOptions``: how the agent runs an episode (``--agent-opt KEY=VALUE``).

The checker's noise, the replan limit, which frames are kept, and what the
Oracle does after a reported failure. One model, one default per option: the
CLI's flags and the run's ``run.json`` both read it.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class AgentOptions(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    checker_flip_p: float = Field(
        0.0, ge=0.0, le=1.0, description="probability that the checker flips a verdict (paper Table III)"
    )
    max_replans: int = Field(5, ge=0, le=1000, description="replans allowed per episode")
    save_frames: bool = Field(
        False, description="render and keep a frame after every step, not only those a model sees"
    )
    oracle_policy: Literal["stop", "skip"] | None = Field(
        None,
        description="the Oracle after a reported failure: stop the episode (official LERa code) "
        "or skip the action (the paper's text); default: the environment's",
    )
