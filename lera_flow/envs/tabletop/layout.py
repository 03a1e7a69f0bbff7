"""Random, non-overlapping start poses and free drop spots on the tabletop workspace.

Start poses come from the scenario's own ``numpy`` Generator (the "poses"
stream) by rejection sampling inside a ``Workspace`` (the official 40 x 40 cm
area with blocks square to the table, or lera-flow's earlier compact one) with
minimum centre distances per pair of object kinds. ``drop_point`` picks where a dropped object is let go: half-way along
the transport, moved along the transport line only when that spot is not free.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict

from lera_flow.envs.tabletop.scene import kind_of
from lera_flow.errors import SimulationError

WORKSPACE_X = (0.34, 0.56)
WORKSPACE_Y = (-0.19, 0.19)
"""The compact layout (``--env-opt layout=compact``): object centres lie in this rectangle
(metres, world frame)."""
OFFICIAL_X = (0.22, 0.62)
OFFICIAL_Y = (-0.20, 0.20)
"""The official layout: a 40 x 40 cm square (the official code's 30-70 cm from the UR5e's base
is out of the xArm6's reach at carry height, so the square sits 8 cm nearer the robot)."""

MIN_DISTANCE: dict[frozenset[str], float] = {
    frozenset({"block"}): 0.15,
    frozenset({"block", "bowl"}): 0.15,
    frozenset({"bowl"}): 0.165,
}
"""Minimum centre distance for a pair of kinds (``{"block"}`` = block-block). The official
scenes keep every pair 15 cm apart, so a block dropped half-way to its target lands at
least 7.5 cm from it (never in the target bowl by luck); bowls are 14 cm across."""
OFFICIAL_MIN_DISTANCE = 0.15
"""The official scenes keep every pair of objects more than 15 cm apart."""
CANDIDATES = 200
"""Positions drawn at once per object; the first that keeps its distances is taken."""

DROP_CLEARANCE = {"block": 0.085, "bowl": 0.135}
"""A drop spot keeps at least this horizontal distance from other objects' centres."""
DROP_AREA_X = (0.30, 0.60)
DROP_AREA_Y = (-0.24, 0.24)

MAX_TRIES = 2000


class Pose(BaseModel):
    model_config = ConfigDict(frozen=True)

    x: float
    y: float
    yaw: float


class Workspace(BaseModel):
    """Where start poses are drawn: the area, the largest block yaw and the pair distances."""

    model_config = ConfigDict(frozen=True)

    x: tuple[float, float]
    y: tuple[float, float]
    max_yaw: float
    """Blocks start turned by up to this much either way (0: square to the table)."""
    min_distance: dict[frozenset[str], float]


COMPACT = Workspace(x=WORKSPACE_X, y=WORKSPACE_Y, max_yaw=math.pi / 4, min_distance=MIN_DISTANCE)
OFFICIAL = Workspace(
    x=OFFICIAL_X, y=OFFICIAL_Y, max_yaw=0.0,
    min_distance={kinds: OFFICIAL_MIN_DISTANCE for kinds in MIN_DISTANCE},
)
WORKSPACES = {"official": OFFICIAL, "compact": COMPACT}
"""``--env-opt layout=NAME``."""


def sample_start_poses(
    objects: Sequence[str], rng: np.random.Generator, workspace: Workspace = OFFICIAL
) -> dict[str, Pose]:
    """Bowls first (they need the most room), then blocks; all draws from ``rng``."""
    order = [o for o in objects if kind_of(o) == "bowl"] + [o for o in objects if kind_of(o) != "bowl"]
    for _ in range(MAX_TRIES):
        poses: dict[str, Pose] = {}
        for name in order:
            pose = _place_one(name, poses, rng, workspace)
            if pose is None:
                break
            poses[name] = pose
        else:
            return {name: poses[name] for name in objects}
    raise SimulationError(f"cannot lay out {len(objects)} objects without overlap")  # pragma: no cover


def _place_one(
    name: str, placed: Mapping[str, Pose], rng: np.random.Generator, workspace: Workspace
) -> Pose | None:
    kind = kind_of(name)
    xs = rng.uniform(*workspace.x, size=CANDIDATES)
    ys = rng.uniform(*workspace.y, size=CANDIDATES)
    yaws = rng.uniform(-workspace.max_yaw, workspace.max_yaw, size=CANDIDATES)
    ok = np.ones(CANDIDATES, dtype=bool)
    for other, p in placed.items():
        ok &= np.hypot(xs - p.x, ys - p.y) >= workspace.min_distance[frozenset({kind, kind_of(other)})]
    hits = np.flatnonzero(ok)
    if hits.size == 0:
        return None
    i = int(hits[0])
    return Pose(x=float(xs[i]), y=float(ys[i]), yaw=float(yaws[i]))


def drop_point(
    start: tuple[float, float],
    target: tuple[float, float],
    others: Mapping[str, tuple[float, float]],
) -> tuple[float, float]:
    """The transport's midpoint, or the nearest free spot along (then beside) the transport line.

    ``others`` are the centres of every object except the held one (the target
    included), so the dropped object lands on the table, away from the target.
    When nothing near the line is free, the roomiest spot of the drop area is used.
    """
    sx, sy = start
    tx, ty = target
    dx, dy = tx - sx, ty - sy
    length = math.hypot(dx, dy) or 1.0
    ux, uy = dx / length, dy / length
    candidates: list[tuple[float, float]] = []
    for side in (0.0, 0.05, -0.05, 0.1, -0.1, 0.15, -0.15):
        for frac in (0.5, 0.4, 0.3, 0.2, 0.1, 0.0, -0.1, -0.2, -0.3):
            candidates.append((sx + dx * frac - uy * side, sy + dy * frac + ux * side))
    inside = [
        (px, py)
        for px, py in candidates
        if DROP_AREA_X[0] <= px <= DROP_AREA_X[1] and DROP_AREA_Y[0] <= py <= DROP_AREA_Y[1]
    ]
    for point in inside:
        if _slack(point, others) >= 0.0:
            return point
    # crowded: the spot on a grid over the drop area that keeps the most room
    grid = [
        (float(px), float(py))
        for px in np.linspace(DROP_AREA_X[0], DROP_AREA_X[1], 13)
        for py in np.linspace(DROP_AREA_Y[0], DROP_AREA_Y[1], 17)
    ]
    return max(inside + grid, key=lambda point: _slack(point, others))


def _slack(point: tuple[float, float], others: Mapping[str, tuple[float, float]]) -> float:
    """Smallest margin between ``point`` and the clearance circle of any object (>= 0: free)."""
    px, py = point
    return min(
        (math.hypot(px - ox, py - oy) - DROP_CLEARANCE[kind_of(name)] for name, (ox, oy) in others.items()),
        default=math.inf,
    )
