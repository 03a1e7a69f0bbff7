"""``VirtualHomeOptions``: the VirtualHome environment's ``--env-opt`` settings.

Imports nothing heavy, so the CLI validates and lists them without the simulator.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from lera_flow.envs.base import EnvOptions

Suite = Literal["chaos", "eai"]


class VirtualHomeOptions(EnvOptions):
    """Which tasks the VirtualHome environment serves."""

    suite: Suite | None = Field(
        None,
        description="chaos (the default): the generated VirtualHome-ChaOS episodes; eai: eai-eval's "
        "real tasks for TrimmedTestScene1 and ChaOS variants of them",
    )
    dataset: str | None = Field(
        None,
        description="your own task file (YAML or JSON, docs/virtualhome.md); replaces the suite",
    )

    @model_validator(mode="after")
    def _one_source(self) -> "VirtualHomeOptions":
        if self.dataset is not None and self.suite is not None:
            raise ValueError("give either suite=... or dataset=PATH (a task file is a suite of its own)")
        return self

    @property
    def tasks_from(self) -> str:
        """``chaos``, ``eai`` or ``file``: where the tasks come from."""
        if self.dataset is not None:
            return "file"
        return self.suite or "chaos"
