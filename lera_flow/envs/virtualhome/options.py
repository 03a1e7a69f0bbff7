"""``VirtualHomeOptions``: the VirtualHome environment's ``--env-opt`` settings.

Imports nothing heavy, so the CLI validates and lists them without the simulator.
"""

from __future__ import annotations

from pydantic import Field

from lera_flow.envs.base import EnvOptions


class VirtualHomeOptions(EnvOptions):
    """Which episodes ``VirtualHomeEnv`` serves."""

    dataset: str | None = Field(
        None, description="a ChaOS dataset file (JSON); default: the shipped chaos_v1.json"
    )
