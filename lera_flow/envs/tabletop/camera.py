"""Renders the VLM's camera frame of a tabletop scene as a PNG ``Image``.

One 240x240 RGB frame from the front of the table (facing the robot), above
it, looking about 40 degrees down with a 90-degree field of view, framed on
the workspace (``OFFICIAL_CAMERA``: the official placement). TinyRenderer by
default (no GPU, no window). Pixel noise comes from the caller's own random stream. Rendering happens only when
the environment is asked for an image.
"""

from __future__ import annotations

import io
import math

import numpy as np
from lera_flow.envs.tabletop.bullet import pb
from PIL import Image as PILImage
from pydantic import BaseModel, ConfigDict

from lera_flow.messages import Image


class CameraSpec(BaseModel):
    """Where the camera is and what it sees."""

    model_config = ConfigDict(frozen=True)

    width: int = 240
    height: int = 240
    fov: float = 90.0
    """Vertical field of view, degrees."""
    target: tuple[float, float, float] = (0.39, 0.0, 0.0)
    distance: float = 0.37
    yaw: float = 90.0
    """Degrees; 90 puts the camera on the +x side, looking back at the robot."""
    pitch: float = -40.0
    near: float = 0.02
    far: float = 3.0
    renderer: int = pb.ER_TINY_RENDERER


def render_rgb(client: int, spec: CameraSpec) -> np.ndarray:
    """An ``(height, width, 3)`` uint8 RGB frame."""
    view = pb.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=spec.target,
        distance=spec.distance,
        yaw=spec.yaw,
        pitch=spec.pitch,
        roll=0.0,
        upAxisIndex=2,
    )
    proj = pb.computeProjectionMatrixFOV(spec.fov, spec.width / spec.height, spec.near, spec.far)
    _, _, rgba, _, _ = pb.getCameraImage(
        spec.width,
        spec.height,
        viewMatrix=view,
        projectionMatrix=proj,
        renderer=spec.renderer,
        flags=pb.ER_NO_SEGMENTATION_MASK,
        lightDirection=(0.6, 0.2, 1.0),
        shadow=0,
        physicsClientId=client,
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(spec.height, spec.width, 4)[:, :, :3]


OFFICIAL_CAMERA = CameraSpec(target=(0.314, 0.0, 0.0), distance=0.607, pitch=-41.25)
"""The official camera placement on the official layout: 35 cm beyond the layout's centre and
40 cm up, looking back at the robot 41.25 degrees down (the central ray meets the table 10.6 cm
short of the centre), 90-degree field of view."""


def add_noise(rgb: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Gaussian pixel noise, ``sigma`` as a fraction of the 0..255 range, as the official renderer
    adds it: each draw cut to a whole number (towards zero), then clipped to 0..255."""
    if sigma <= 0:
        return rgb
    noise = np.trunc(rng.normal(0.0, sigma * 255.0, size=rgb.shape)).astype(np.int32)
    return np.clip(rgb.astype(np.int32) + noise, 0, 255).astype(np.uint8)


def encode_png(rgb: np.ndarray, label: str = "camera frame") -> Image:
    buf = io.BytesIO()
    PILImage.fromarray(rgb, mode="RGB").save(buf, format="PNG", compress_level=1)
    return Image(png=buf.getvalue(), label=label)


def camera_position(spec: CameraSpec) -> tuple[float, float, float]:
    """World position of the camera (for tests and docs)."""
    yaw, pitch = math.radians(spec.yaw), math.radians(spec.pitch)
    dx = math.cos(pitch) * math.cos(yaw - math.pi / 2)
    dy = math.cos(pitch) * math.sin(yaw - math.pi / 2)
    dz = -math.sin(pitch)
    tx, ty, tz = spec.target
    return (tx + spec.distance * dx, ty + spec.distance * dy, tz + spec.distance * dz)
