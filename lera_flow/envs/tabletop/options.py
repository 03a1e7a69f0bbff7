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
Grasp = Literal["friction", "assisted"]
Layout = Literal["official", "compact"]
Home = Literal["centre", "edge"]
OFFICIAL_NOISE = 3.0 / 255.0
"""The official renderer adds Gaussian noise of std 3 (of 255) to every frame's pixels."""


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
        OFFICIAL_NOISE, ge=0.0, le=1.0,
        description="std of Gaussian pixel noise on frames (0..1 of full scale; default 3/255 as the "
        "official renderer, 0 = clean frames)",
    )
    grasp: Grasp = Field(
        "friction",
        description="'friction' = fingers hold a block by friction at a fixed gripper yaw, a drop lets "
        "it go with the arm moving, from the official carry height (official); 'assisted' = a rigid "
        "grasp turned to the block's yaw that squares tilted blocks, drops with the arm stopped",
    )
    layout: Layout = Field(
        "official",
        description="start layout and camera: 'official' = 40x40 cm, blocks square to the table, the "
        "official camera placement; 'compact' = 22x38 cm, blocks turned up to 45 degrees, the nearer camera",
    )
    home: Home = Field(
        "centre",
        description="rest pose of the gripper: 'centre' = 20 cm above the layout's centre (official), "
        "'edge' = low at the robot's edge of the workspace",
    )
    task_text: TaskText = Field(
        "official",
        description="task wording: 'official' = the official goal texts' information (terse), "
        "'clear' = lera-flow's earlier texts (tasks 5, 6, 10 spell out the mapping or order)",
    )
    lowpoly_robot: bool = Field(True, description="render a decimated robot mesh (same physics)")
