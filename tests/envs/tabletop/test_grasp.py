"""Where the gripper meets the scene: grasp tolerance, landing surfaces, tilt."""

from __future__ import annotations

import math

import pytest

from lera_flow.envs.tabletop.grasp import GRASP_TOLERANCE_XY, block_at, surface_under, tilt
from lera_flow.envs.tabletop.scene import BLOCK_HALF, BOWL_FLOOR

SCENE = {
    "cyan block": (0.40, 0.00, 0.02),
    "gray block": (0.40, 0.00, 0.06),  # stacked on cyan
    "pink block": (0.50, 0.10, 0.02),
    "red bowl": (0.45, -0.15, 0.0),
}


def test_a_gripper_holds_only_a_block_really_there() -> None:
    assert block_at((0.50, 0.10, 0.02), SCENE) == "pink block"
    assert block_at((0.50 + 0.9 * GRASP_TOLERANCE_XY, 0.10, 0.02), SCENE) == "pink block"
    assert block_at((0.50 + 1.1 * GRASP_TOLERANCE_XY, 0.10, 0.02), SCENE) is None  # a stale pose
    assert block_at((0.45, -0.15, 0.0), SCENE) is None  # bowls are never grasped
    assert block_at((0.40, 0.00, 0.06), SCENE) == "gray block"  # the height tells stacked blocks apart
    assert block_at((0.50, 0.10, 0.02), SCENE, exclude=("pink block",)) is None


def test_a_lowered_block_stops_on_the_highest_surface_below() -> None:
    assert surface_under(0.30, 0.20, SCENE) == 0.0  # the table
    assert surface_under(0.45, -0.15, SCENE) == pytest.approx(BOWL_FLOOR)
    assert surface_under(0.41, 0.01, SCENE) == pytest.approx(0.06 + BLOCK_HALF)  # the top of the stack
    assert surface_under(0.50, 0.10, SCENE, exclude=("pink block",)) == 0.0


def test_tilt_is_the_angle_to_the_nearest_face_normal() -> None:
    flat = [(1, 0, 0), (0, 1, 0), (0, 0, 1)]
    assert tilt(flat) == pytest.approx(0.0)
    on_its_side = [(0, 0, -1), (0, 1, 0), (1, 0, 0)]
    assert tilt(on_its_side) == pytest.approx(0.0)
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    leaning = [(c, 0, -s), (0, 1, 0), (s, 0, c)]
    assert math.degrees(tilt(leaning)) == pytest.approx(30.0)
