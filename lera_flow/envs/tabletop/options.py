"""``TabletopOptions``: the tabletop environment's ``--env-opt`` settings.

Imports nothing heavy, so the CLI validates and lists them without PyBullet.
"""

from __future__ import annotations

from pydantic import Field

from lera_flow.envs.base import EnvOptions


class TabletopOptions(EnvOptions):
    """Drop injection, rendering and robot-model settings of ``TabletopEnv``."""

    drops: bool = Field(True, description="inject drops during place (the paper's failure)")
    drop_probability: float = Field(
        0.5, ge=0.0, le=1.0, description="chance that each of the first drop_places place calls drops"
    )
    drop_places: int = Field(
        3, ge=0, le=1000, description="how many place calls (counting every place) may drop"
    )
    render_noise: float = Field(
        0.0, ge=0.0, le=1.0, description="std of Gaussian pixel noise on frames (0..1 of full scale)"
    )
    lowpoly_robot: bool = Field(True, description="render a decimated robot mesh (same physics)")
