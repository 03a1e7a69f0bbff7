"""The camera frame: 240x240 PNG in which every block is clearly visible."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image as PILImage

from lera_flow.envs.tabletop import TabletopEnv
from lera_flow.envs.tabletop.scene import COLORS


def _rgb(png: bytes) -> np.ndarray:
    return np.asarray(PILImage.open(io.BytesIO(png)).convert("RGB")).astype(float)


def _pixels_of(rgb: np.ndarray, color: str) -> int:
    """Pixels whose chromaticity matches ``color`` (shading-invariant)."""
    target = np.array(COLORS[color][:3])
    chroma = rgb / (rgb.sum(-1, keepdims=True) + 1e-6)
    mask = (np.abs(chroma - target / target.sum()).sum(-1) < 0.06) & (rgb.sum(-1) > 60)
    return int(mask.sum())


@pytest.fixture(scope="module")
def env():
    e = TabletopEnv()
    yield e
    e.close()


def test_frame_is_a_240x240_rgb_png(env: TabletopEnv) -> None:
    env.reset(1, 0)
    image = env.render()
    frame = PILImage.open(io.BytesIO(image.png))
    assert frame.format == "PNG" and frame.size == (240, 240) and frame.mode == "RGB"


@pytest.mark.parametrize("run", range(3))
def test_every_block_covers_at_least_an_8px_square(env: TabletopEnv, run: int) -> None:
    # task 1: cyan, pink, brown blocks have colors nothing else in the scene has; the official
    # camera sees the 40 x 40 cm layout from 35 cm beyond its centre, so blocks are small
    env.reset(1, run)
    rgb = _rgb(env.render().png)
    for color in ("cyan", "pink", "brown"):
        assert _pixels_of(rgb, color) >= 64, (run, color)


def test_the_compact_layouts_nearer_camera_shows_blocks_larger() -> None:
    compact = TabletopEnv(layout="compact", render_noise=0.0)
    try:
        compact.reset(1, 0)
        rgb = _rgb(compact.render().png)
        assert all(_pixels_of(rgb, color) >= 144 for color in ("cyan", "pink", "brown"))
    finally:
        compact.close()


def test_frames_carry_the_official_noise_by_default() -> None:
    noisy, clean = TabletopEnv(), TabletopEnv(render_noise=0.0)
    try:
        noisy.reset(1, 0)
        clean.reset(1, 0)
        diff = _rgb(noisy.render().png) - _rgb(clean.render().png)
        inside = diff[(diff > -200) & (diff < 200)]  # away from clipping at 0 and 255
        assert 2.0 < float(np.std(inside)) < 3.5  # std 3 of 255, each draw cut towards zero
        assert float(np.abs(diff).max()) <= 20
    finally:
        noisy.close()
        clean.close()


def test_render_noise_is_seeded_and_separate() -> None:
    noisy = TabletopEnv(render_noise=0.05)
    try:
        noisy.reset(2, 1)
        a = noisy.render().png
        noisy.reset(2, 1)
        assert noisy.render().png == a
        clean = TabletopEnv()
        try:
            clean.reset(2, 1)
            assert clean.render().png != a
        finally:
            clean.close()
    finally:
        noisy.close()
