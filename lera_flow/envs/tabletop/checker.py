"""The geometric checker: is one object on top of another (or inside a bowl)?

A block is on a bowl when its centre is within 6 cm of the bowl's axis and
its bottom is at or above the bowl's floor (a cube on the table next to a bowl
is not in it; a cube stacked on another cube inside the bowl is). A block is
on a block when their centres are within 4 cm horizontally and it is at least
half a block above the support's centre. Used for ``place`` verdicts, goal
pairs and ``done()``; reading poses from PyBullet is the environment's job.
"""

from __future__ import annotations

import math

from lera_flow.envs.tabletop.scene import BLOCK_HALF, BOWL_FLOOR

BOWL_RADIUS_TEST = 0.06
BLOCK_RADIUS_TEST = 0.04
FLOOR_TOLERANCE = 0.004
"""A block's bottom may sit this much below the bowl floor top (contact penetration)."""

Position = tuple[float, float, float]


def horizontal_distance(a: Position, b: Position) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def on_bowl(block: Position, bowl: Position) -> bool:
    bottom = block[2] - BLOCK_HALF
    return horizontal_distance(block, bowl) < BOWL_RADIUS_TEST and bottom > bowl[2] + BOWL_FLOOR - FLOOR_TOLERANCE


def on_block(block: Position, support: Position) -> bool:
    return horizontal_distance(block, support) < BLOCK_RADIUS_TEST and block[2] >= support[2] + BLOCK_HALF


def on_top(obj: Position, support: Position, support_kind: str) -> bool:
    """``obj`` (a block) rests on ``support`` of kind ``"bowl"`` or ``"block"``."""
    if support_kind == "bowl":
        return on_bowl(obj, support)
    return on_block(obj, support)


def rests_directly_on(block: Position, support: Position) -> bool:
    """``block`` sits right on the block ``support`` (one level up, not higher in a stack)."""
    rise = block[2] - support[2]
    return horizontal_distance(block, support) < BLOCK_RADIUS_TEST and 1.25 * BLOCK_HALF < rise < 3 * BLOCK_HALF
