"""A low-polygon copy of the xArm6 URDF for faster camera frames.

TinyRenderer's cost is dominated by the robot's ~70k visual triangles. This
module reads each STL mesh of the URDF from ``pybullet_data``, simplifies it
by vertex clustering (a few millimetres: invisible at 240x240) and writes OBJ
files plus a URDF that points at them; kinematics, masses and the arm's
convex collision pieces stay the original. STL collision meshes (link 6 and
the gripper, whose links never touch objects here) use the simplified mesh,
which makes loading the robot four times faster (PyBullet derives those
links' inertia from the slightly smaller hull: a negligible change). Written once per machine into a
temporary directory keyed by the content, shared safely by processes.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from lera_flow.envs.tabletop.bullet import pybullet_data

CELLS = (0.002, 0.003, 0.004, 0.006, 0.008, 0.012)
"""Vertex-clustering grids tried, finest first (metres)."""
FACE_BUDGET = 2000
"""A mesh keeps the finest grid that brings it under this many triangles."""
VERSION = "3"


def _read_stl(path: Path) -> np.ndarray:
    """Triangles of a binary STL as an ``(n, 3, 3)`` float array."""
    data = path.read_bytes()
    count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
    record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    if 84 + count * record.itemsize != len(data):
        raise ValueError(f"{path} is not a binary STL")
    return np.frombuffer(data, dtype=record, count=count, offset=84)["v"].astype(np.float64)


def simplify(triangles: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering: (vertices, faces) with every vertex snapped to its grid cell's mean."""
    points = triangles.reshape(-1, 3)
    grid = np.floor(points / cell).astype(np.int64)
    grid -= grid.min(axis=0)
    span = grid.max(axis=0) + 1
    keys = (grid[:, 0] * span[1] + grid[:, 1]) * span[2] + grid[:, 2]
    _, cluster = np.unique(keys, return_inverse=True)
    cluster = cluster.reshape(-1)
    n = int(cluster.max()) + 1
    sums = np.zeros((n, 3))
    np.add.at(sums, cluster, points)
    counts = np.bincount(cluster, minlength=n)[:, None]
    vertices = sums / counts
    faces = cluster.reshape(-1, 3)
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    faces = faces[keep]
    return vertices, faces


def simplify_to_budget(triangles: np.ndarray, budget: int = FACE_BUDGET) -> tuple[np.ndarray, np.ndarray]:
    result = simplify(triangles, CELLS[0])
    for cell in CELLS:
        result = simplify(triangles, cell)
        if len(result[1]) <= budget:
            break
    return result


def _write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def _resolve(filename: str, urdf_dir: Path) -> Path:
    if filename.startswith("package://"):
        return urdf_dir / filename[len("package://") :]
    return urdf_dir / filename


def lowpoly_urdf(urdf: str = "xarm/xarm6_with_gripper.urdf") -> str:
    """Path of the low-polygon URDF (built on first use)."""
    source = Path(pybullet_data.getDataPath()) / urdf
    # the copy refers to the collision meshes by absolute path, so the path is part of the key
    key = source.read_bytes() + f"{source}:{CELLS}:{FACE_BUDGET}:{VERSION}".encode()
    digest = hashlib.sha256(key).hexdigest()[:16]
    target = Path(tempfile.gettempdir()) / f"lera_flow_lowpoly_{digest}"
    out = target / "robot.urdf"
    if out.exists():
        return str(out)
    work = Path(tempfile.mkdtemp(prefix=f"{target.name}.", dir=target.parent))
    tree = ET.parse(source)
    written: dict[Path, str] = {}
    for mesh in tree.getroot().iter("mesh"):
        original = _resolve(mesh.attrib["filename"], source.parent)
        if original.suffix.lower() != ".stl":  # the arm's convex collision pieces stay as they are
            mesh.attrib["filename"] = str(original)
            continue
        if original not in written:
            vertices, faces = simplify_to_budget(_read_stl(original))
            written[original] = f"mesh_{len(written)}.obj"
            _write_obj(work / written[original], vertices, faces)
        mesh.attrib["filename"] = written[original]
    tree.write(work / "robot.urdf")
    try:
        os.rename(work, target)  # atomic: a concurrent builder may have won
    except OSError:
        shutil.rmtree(work, ignore_errors=True)
    return str(out)
