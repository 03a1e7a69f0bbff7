"""Start poses: seeded, inside the workspace, non-overlapping; drop spots are free."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from lera_flow.envs.tabletop import TASKS
from lera_flow.envs.tabletop.layout import (
    COMPACT,
    DROP_CLEARANCE,
    OFFICIAL,
    Workspace,
    drop_point,
    sample_start_poses,
)
from lera_flow.envs.tabletop.scene import kind_of


@pytest.mark.parametrize("workspace", [OFFICIAL, COMPACT], ids=["official", "compact"])
@pytest.mark.parametrize("task", TASKS, ids=lambda t: f"task{t.task_id}")
def test_start_poses_do_not_overlap(task, workspace: Workspace) -> None:
    for run in range(10):
        poses = sample_start_poses(task.objects, np.random.default_rng([100 * task.task_id + run, 0]), workspace)
        assert set(poses) == set(task.objects)
        for p in poses.values():
            assert workspace.x[0] <= p.x <= workspace.x[1] and workspace.y[0] <= p.y <= workspace.y[1]
            assert abs(p.yaw) <= workspace.max_yaw
        for (a, pa), (b, pb_) in itertools.combinations(poses.items(), 2):
            need = workspace.min_distance[frozenset({kind_of(a), kind_of(b)})]
            assert math.hypot(pa.x - pb_.x, pa.y - pb_.y) >= need, (a, b)


def test_the_official_layout_is_a_40cm_square_with_square_blocks_15cm_apart() -> None:
    assert OFFICIAL.x[1] - OFFICIAL.x[0] == pytest.approx(0.40)
    assert OFFICIAL.y[1] - OFFICIAL.y[0] == pytest.approx(0.40)
    assert OFFICIAL.max_yaw == 0.0 and set(OFFICIAL.min_distance.values()) == {0.15}
    spread = sample_start_poses(TASKS[4].objects, np.random.default_rng([1, 0]), OFFICIAL)
    assert all(p.yaw == 0.0 for p in spread.values())


def test_same_seed_same_poses_other_seed_other_poses() -> None:
    objects = TASKS[7].objects
    a = sample_start_poses(objects, np.random.default_rng([801, 0]))
    b = sample_start_poses(objects, np.random.default_rng([801, 0]))
    c = sample_start_poses(objects, np.random.default_rng([802, 0]))
    assert a == b
    assert a != c


def test_drop_point_is_the_midpoint_when_free() -> None:
    assert drop_point((0.35, -0.15), (0.55, 0.15), {"red bowl": (0.55, 0.15)}) == pytest.approx((0.45, 0.0))


def test_drop_point_avoids_the_target_and_other_objects() -> None:
    # a short transport: the midpoint would be inside the bowl
    others = {"red bowl": (0.45, 0.0), "gray block": (0.40, 0.10)}
    px, py = drop_point((0.45, 0.12), (0.45, 0.0), others)
    for name, (ox, oy) in others.items():
        assert math.hypot(px - ox, py - oy) >= DROP_CLEARANCE[kind_of(name)]


def test_crowded_drop_still_lands_away_from_the_bowl() -> None:
    # scenario (8, 24) before the fix: every spot near the transport was taken,
    # and the midpoint (inside the blue bowl) was used
    others = {
        "blue bowl": (0.494, -0.061),
        "yellow bowl": (0.554, 0.148),
        "blue block": (0.383, 0.106),
        "yellow block": (0.356, 0.033),
        "green block": (0.386, -0.149),
    }
    px, py = drop_point((0.371, -0.042), (0.494, -0.061), others)
    assert math.hypot(px - 0.494, py + 0.061) >= DROP_CLEARANCE["bowl"]
