"""The low-polygon robot: far fewer triangles, same kinematics and masses as the pybullet_data original."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pybullet_data

from lera_flow.envs.tabletop.lowpoly import lowpoly_urdf, simplify
from lera_flow.envs.tabletop.scene import ROBOT_URDF


def test_vertex_clustering_merges_dense_vertices() -> None:
    # a finely tessellated unit square: 2 * 50 * 50 triangles
    n = 50
    xs = np.linspace(0.0, 0.1, n + 1)
    tris = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = (xs[i], xs[j]), (xs[i + 1], xs[j]), (xs[i + 1], xs[j + 1]), (xs[i], xs[j + 1])
            tris += [[(*a, 0), (*b, 0), (*c, 0)], [(*a, 0), (*c, 0), (*d, 0)]]
    vertices, faces = simplify(np.array(tris), cell=0.02)
    assert 0 < len(faces) < len(tris) / 20
    assert vertices.min() >= -1e-9 and vertices.max() <= 0.1 + 1e-9


def test_lowpoly_robot_has_the_original_kinematics() -> None:
    client = pb.connect(pb.DIRECT)
    try:
        pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        original = pb.loadURDF(ROBOT_URDF, useFixedBase=True, physicsClientId=client)
        low = pb.loadURDF(lowpoly_urdf(), useFixedBase=True, physicsClientId=client)
        n = pb.getNumJoints(original, physicsClientId=client)
        assert pb.getNumJoints(low, physicsClientId=client) == n
        q = [0.3, -0.4, -0.6, 0.2, 0.9, -0.1]
        for body in (original, low):
            for joint, angle in zip(range(1, 7), q):
                pb.resetJointState(body, joint, angle, physicsClientId=client)
        for link in range(n):
            a = pb.getLinkState(original, link, computeForwardKinematics=1, physicsClientId=client)
            b = pb.getLinkState(low, link, computeForwardKinematics=1, physicsClientId=client)
            assert np.allclose(a[4], b[4]) and np.allclose(a[5], b[5])
            dyn_a = pb.getDynamicsInfo(original, link, physicsClientId=client)
            dyn_b = pb.getDynamicsInfo(low, link, physicsClientId=client)
            assert dyn_a[0] == dyn_b[0]  # mass (PyBullet derives inertia from the collision shapes)
    finally:
        pb.disconnect(client)


def test_lowpoly_visuals_are_small() -> None:
    from pathlib import Path

    directory = Path(lowpoly_urdf()).parent
    faces = sum(line.startswith("f ") for obj in directory.glob("*.obj") for line in obj.read_text().splitlines())
    assert 0 < faces < 30_000  # the original visual meshes have ~70k triangles
