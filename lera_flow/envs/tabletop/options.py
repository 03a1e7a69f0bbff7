"""``TabletopOptions``: the tabletop environment's ``--env-opt`` settings.

The defaults are the official LERa protocol (``docs/fidelity.md``); the
forgiving behaviours of earlier lera-flow versions stay available by name.
Imports nothing heavy, so the CLI validates and lists them without PyBullet.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from lera_flow.envs.base import EnvOptions

PoseSource = Literal["believed", "true"]
DropLanding = Literal["physical", "free_spot"]
Detection = Literal["official", "true_outcome"]
TaskText = Literal["official", "clear"]


class TabletopOptions(EnvOptions):
    """Protocol, drop injection, rendering and robot-model settings of ``TabletopEnv``."""

    drops: bool = Field(True, description="inject drops during place (the paper's failure)")
    drop_probability: float = Field(
        0.5, ge=0.0, le=1.0, description="chance that each of the first drop_places place calls drops"
    )
    drop_places: int = Field(
        3, ge=0, le=1000, description="how many place calls (counting every place) may drop"
    )
    poses: PoseSource = Field(
        "believed",
        description="where pick and place go: 'believed' = the pose last located (official), "
        "'true' = the object's true pose (forgiving: locate is not needed)",
    )
    drop_landing: DropLanding = Field(
        "physical",
        description="'physical' = the block falls where physics puts it (official), "
        "'free_spot' = it is let go over a free spot of the table (forgiving)",
    )
    detection: Detection = Field(
        "official",
        description="what the checker reports: 'official' rules (pick never fails, place fails "
        "unless the picked block ends on the target) or 'true_outcome'",
    )
    render_noise: float = Field(
        0.0, ge=0.0, le=1.0, description="std of Gaussian pixel noise on frames (0..1 of full scale)"
    )
    task_text: TaskText = Field(
        "official",
        description="task wording: 'official' = the official goal texts' information (terse), "
        "'clear' = lera-flow's earlier texts (tasks 5, 6, 10 spell out the mapping or order)",
    )
    lowpoly_robot: bool = Field(True, description="render a decimated robot mesh (same physics)")
