"""Where the gripper meets the scene: which block a closing gripper holds, what a lowered block rests on.

Pure functions over object positions that the environment reads from PyBullet;
moving the arm is ``robot``, deciding what an action does is ``env``.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

from lera_flow.envs.tabletop.scene import BLOCK_HALF, BOWL_FLOOR, BOWL_RADIUS, BOWL_WALL, TABLE_TOP, kind_of

Position = tuple[float, float, float]

GRASP_TOLERANCE_XY = 0.02
"""A block counts as between the fingers when its centre is this close horizontally (half a cube)."""
GRASP_TOLERANCE_Z = 0.025
MAX_GRASP_TILT = math.radians(45.0)
"""A cube tilted more than this from resting on a face cannot be grasped from above."""
SQUARE_TILT = math.radians(5.0)
"""A grasped cube tilted more than this is turned flat between the jaws."""
FOOTPRINT = 2 * BLOCK_HALF
"""A lowered cube lands on a block whose centre is closer than this horizontally."""


def block_at(point: Position, positions: Mapping[str, Position], exclude: Sequence[str] = ()) -> str | None:
    """The block a gripper closing at ``point`` would hold: the nearest one really there, within
    the grasp tolerance (a stale pose holds nothing), or None."""
    near = [
        (math.hypot(p[0] - point[0], p[1] - point[1]), name)
        for name, p in positions.items()
        if kind_of(name) == "block"
        and name not in exclude
        and math.hypot(p[0] - point[0], p[1] - point[1]) < GRASP_TOLERANCE_XY
        and abs(p[2] - point[2]) < GRASP_TOLERANCE_Z
    ]
    return min(near)[1] if near else None


def surface_under(x: float, y: float, positions: Mapping[str, Position], exclude: Sequence[str] = ()) -> float:
    """Height of the highest surface a block lowered at (x, y) would stop on (the table, a bowl's
    floor or a block's top), as the official "descend until contact" finds it."""
    top = TABLE_TOP
    for name, (px, py, pz) in positions.items():
        if name in exclude:
            continue
        distance = math.hypot(px - x, py - y)
        if kind_of(name) == "bowl" and distance < BOWL_RADIUS - BOWL_WALL:
            top = max(top, pz + BOWL_FLOOR)
        elif kind_of(name) == "block" and distance < FOOTPRINT:
            top = max(top, pz + BLOCK_HALF)
    return top


def tilt(up_axes: Sequence[Sequence[float]]) -> float:
    """Angle (radians) between world up and the cube's nearest face normal.

    ``up_axes`` are the cube's three body axes in world coordinates (unit vectors).
    """
    best = max(abs(axis[2]) for axis in up_axes)
    return math.acos(min(1.0, best))
