"""Builds the tabletop scene in a PyBullet DIRECT client: table, xArm6, cubes and bowls.

Only ``pybullet_data`` (the robot) and code (table, 4 cm cubes, compound-box
bowls) are used; the robot's visuals may come from ``lowpoly``. A scene is
rebuilt from scratch in its client for every scenario (``resetSimulation``),
because PyBullet's broadphase keeps history that ``restoreState`` does not
reset. Robot motion is ``robot``; start poses are ``layout``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lera_flow.envs.tabletop.bullet import pb
from lera_flow.envs.tabletop.bullet import pybullet_data

from lera_flow.errors import SimulationError

TIME_STEP = 1.0 / 240.0
SOLVER_ITERATIONS = 10

BLOCK_HALF = 0.02
"""Half the edge of a cube (4 cm cubes)."""
BLOCK_MASS = 0.05

BOWL_RADIUS = 0.07
"""Outer radius of a bowl (14 cm across)."""
BOWL_HEIGHT = 0.05
BOWL_FLOOR = 0.008
"""Thickness of the bowl's floor disc; its top is the bowl's floor."""
BOWL_WALL = 0.004
BOWL_WALLS = 12

TABLE_TOP = 0.0
"""World z of the table top (everything stands on it)."""
TABLE_HALF = (0.55, 0.6, 0.02)
TABLE_CENTRE = (0.35, 0.0)

ROBOT_URDF = "xarm/xarm6_with_gripper.urdf"

COLORS: dict[str, tuple[float, float, float, float]] = {
    "blue": (0.16, 0.36, 0.85, 1.0),
    "red": (0.90, 0.15, 0.15, 1.0),
    "green": (0.15, 0.65, 0.20, 1.0),
    "yellow": (0.98, 0.85, 0.10, 1.0),
    "cyan": (0.10, 0.85, 0.90, 1.0),
    "gray": (0.50, 0.50, 0.50, 1.0),
    "pink": (1.00, 0.55, 0.75, 1.0),
    "brown": (0.50, 0.30, 0.12, 1.0),
}
TABLE_COLOR = (0.80, 0.70, 0.55, 1.0)


def kind_of(name: str) -> str:
    """``"red bowl"`` -> ``"bowl"``, ``"cyan block"`` -> ``"block"``."""
    return name.rsplit(" ", 1)[-1]


def color_of(name: str) -> str:
    return name.rsplit(" ", 1)[0]


@dataclass
class Scene:
    """Body ids of one built scene, in its own physics client."""

    client: int
    robot: int
    table: int
    bodies: dict[str, int]
    """Object name (``"cyan block"``) -> body id."""

    def close(self) -> None:
        if pb.isConnected(self.client):
            pb.disconnect(self.client)


def _make_block(client: int, color: str, position: tuple[float, float, float]) -> int:
    half = [BLOCK_HALF] * 3
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=COLORS[color], physicsClientId=client)
    body = pb.createMultiBody(BLOCK_MASS, col, vis, basePosition=position, physicsClientId=client)
    pb.changeDynamics(body, -1, lateralFriction=0.8, spinningFriction=0.001, physicsClientId=client)
    return body


def _make_bowl(client: int, color: str, position: tuple[float, float, float]) -> int:
    """A floor disc plus ``BOWL_WALLS`` thin boxes standing on it; COM at the base frame.

    Bowls are static bodies (mass 0): the protocol never moves a bowl, and a
    dynamic compound bowl resting on the table costs as much per step as the
    rest of the scene. Cubes collide with its floor and walls as usual.
    """
    types = [pb.GEOM_CYLINDER]
    radii = [BOWL_RADIUS]
    lengths = [BOWL_FLOOR]
    half_extents: list[list[float]] = [[0.0, 0.0, 0.0]]
    positions = [[0.0, 0.0, BOWL_FLOOR / 2]]
    orientations = [[0.0, 0.0, 0.0, 1.0]]
    wall_h = BOWL_HEIGHT - BOWL_FLOOR
    ring = BOWL_RADIUS - BOWL_WALL
    half_width = ring * math.tan(math.pi / BOWL_WALLS) + BOWL_WALL / 2
    for i in range(BOWL_WALLS):
        angle = 2 * math.pi * i / BOWL_WALLS
        types.append(pb.GEOM_BOX)
        radii.append(0.0)
        lengths.append(0.0)
        half_extents.append([BOWL_WALL / 2, half_width, wall_h / 2])
        positions.append([ring * math.cos(angle), ring * math.sin(angle), BOWL_FLOOR + wall_h / 2])
        orientations.append(list(pb.getQuaternionFromEuler((0.0, 0.0, angle))))
    col = pb.createCollisionShapeArray(
        shapeTypes=types,
        radii=radii,
        halfExtents=half_extents,
        lengths=lengths,
        collisionFramePositions=positions,
        collisionFrameOrientations=orientations,
        physicsClientId=client,
    )
    rgba = list(COLORS[color])
    vis = pb.createVisualShapeArray(
        shapeTypes=types,
        radii=radii,
        halfExtents=half_extents,
        lengths=lengths,
        rgbaColors=[rgba] * len(types),
        visualFramePositions=positions,
        visualFrameOrientations=orientations,
        physicsClientId=client,
    )
    body = pb.createMultiBody(
        0.0,  # static: bowls are never picked, and static bowls halve the step cost
        col,
        vis,
        basePosition=position,
        baseInertialFramePosition=[0.0, 0.0, 0.0],
        physicsClientId=client,
    )
    pb.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=client)
    return body


def _make_table(client: int) -> int:
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=TABLE_HALF, physicsClientId=client)
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=TABLE_HALF, rgbaColor=TABLE_COLOR, physicsClientId=client)
    position = (TABLE_CENTRE[0], TABLE_CENTRE[1], TABLE_TOP - TABLE_HALF[2])
    body = pb.createMultiBody(0.0, col, vis, basePosition=position, physicsClientId=client)
    pb.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=client)
    return body


def parking_position(index: int) -> tuple[float, float, float]:
    """Where a new object waits until it is put at its start pose: under the table, apart."""
    return (-1.0 - 0.3 * index, 0.0, -1.0)


def build_scene(objects: tuple[str, ...], robot_urdf: str = ROBOT_URDF, client: int | None = None) -> Scene:
    """Build table, robot and ``objects`` (at parking spots) in a fresh world; nothing is stepped.

    ``client`` is emptied with ``resetSimulation`` and reused; None connects a
    new DIRECT client. ``robot_urdf`` may be a low-polygon copy
    (``lowpoly.lowpoly_urdf``): same kinematics and collisions, cheaper frames.
    """
    if client is None:
        try:
            client = pb.connect(pb.DIRECT)
        except pb.error as exc:  # pragma: no cover - pybullet failure
            raise SimulationError(f"cannot start PyBullet: {exc}") from exc
    else:
        pb.resetSimulation(physicsClientId=client)
    pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    pb.setPhysicsEngineParameter(
        fixedTimeStep=TIME_STEP,
        numSolverIterations=SOLVER_ITERATIONS,
        deterministicOverlappingPairs=1,
        physicsClientId=client,
    )
    table = _make_table(client)
    try:
        robot = pb.loadURDF(
            robot_urdf,
            basePosition=(0.0, 0.0, TABLE_TOP),
            useFixedBase=True,
            flags=0,  # caching graphics shapes costs more than it saves when the world is rebuilt
            physicsClientId=client,
        )
    except pb.error as exc:  # pragma: no cover - broken pybullet_data
        pb.disconnect(client)
        raise SimulationError(f"cannot load {robot_urdf}: {exc}") from exc
    bodies: dict[str, int] = {}
    for index, name in enumerate(objects):
        x, y, _ = parking_position(index)
        if kind_of(name) == "bowl":
            bodies[name] = _make_bowl(client, color_of(name), (x, y, TABLE_TOP))
        elif kind_of(name) == "block":
            bodies[name] = _make_block(client, color_of(name), (x, y, TABLE_TOP + BLOCK_HALF))
        else:
            pb.disconnect(client)
            raise SimulationError(f"unknown object kind in {name!r} (expected '<color> block' or '<color> bowl')")
    # The robot never collides with the table it is bolted to.
    for link in range(-1, pb.getNumJoints(robot, physicsClientId=client)):
        pb.setCollisionFilterPair(robot, table, link, -1, 0, physicsClientId=client)
    return Scene(client=client, robot=robot, table=table, bodies=bodies)
